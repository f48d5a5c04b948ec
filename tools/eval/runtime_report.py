#!/usr/bin/python3
"""Runtime analysis of licd runs (the paper's runtime figure, Sec. VII): reads the STATS.csv
files that `lic-replay --stats-out` writes (one row per camera or LiDAR update, thread CPU ms per
stage; docs/evaluation.md), prints mean / median / p99 per stage and sensor as a Markdown table
and, with --plots DIR, draws runtime_stages.png (per-stage distributions), runtime_timeline.png
(stacked stage times over the run) and runtime_counts.png (features and planes per update).

  python3 tools/eval/runtime_report.py STATS.csv [STATS2.csv ...] [--plots DIR] [--markdown FILE]
"""
import argparse
import csv
import math
import pathlib
import sys

# Stages per sensor, in pipeline order: (column, label).
STAGES = {
    "lidar": [("propagation_ms", "propagation"), ("deskew_ms", "deskew"),
              ("extraction_ms", "planar extraction"), ("plane_tracking_ms", "plane tracking"),
              ("msckf_plane_ms", "MSCKF plane update"), ("slam_plane_ms", "SLAM plane update"),
              ("marginalization_ms", "marginalization"), ("total_ms", "total")],
    "cam": [("propagation_ms", "propagation"), ("visual_tracking_ms", "visual tracking (KLT)"),
            ("msckf_point_ms", "MSCKF point update"), ("slam_point_ms", "SLAM point update"),
            ("marginalization_ms", "marginalization"), ("total_ms", "total")],
}
COUNTS = {"lidar": [("planar_points", "planar points"), ("tracked_points", "tracked points"),
                    ("msckf_planes", "MSCKF planes"), ("slam_planes", "SLAM planes")],
          "cam": [("msckf_points", "MSCKF points"), ("slam_points", "SLAM points")]}
TITLES = {"lidar": "LiDAR-IMU", "cam": "IMU-camera"}


class StatsError(Exception):
    pass


def sensor_kind(name):
    for kind in STAGES:
        if name.startswith(kind):
            return kind
    raise StatsError(f"unknown sensor '{name}'")


def read_stats(paths):
    """{kind: {column: [values]}} over all files; malformed files are errors naming the line."""
    data = {kind: {} for kind in STAGES}
    for path in paths:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            if reader.fieldnames is None or "sensor" not in reader.fieldnames:
                raise StatsError(f"{path}: no STATS.csv header")
            for line, row in enumerate(reader, start=2):
                try:
                    kind = sensor_kind(row["sensor"])
                    values = {k: float(v) for k, v in row.items() if k != "sensor"}
                except (StatsError, ValueError, TypeError) as e:
                    raise StatsError(f"{path}:{line}: {e}") from None
                if not all(math.isfinite(v) for v in values.values()):
                    raise StatsError(f"{path}:{line}: non-finite value")
                for k, v in values.items():
                    data[kind].setdefault(k, []).append(v)
    return data


def percentile(values, q):
    """Linear interpolation between closest ranks (numpy's default)."""
    s = sorted(values)
    pos = (len(s) - 1) * q / 100.0
    lo = math.floor(pos)
    hi = min(lo + 1, len(s) - 1)
    return s[lo] + (s[hi] - s[lo]) * (pos - lo)


def summary(data):
    """[(kind, label, n, mean, median, p99)] for every stage with data."""
    rows = []
    for kind, stages in STAGES.items():
        for column, label in stages:
            v = data[kind].get(column, [])
            if v:
                rows.append((kind, label, len(v), sum(v) / len(v), percentile(v, 50), percentile(v, 99)))
    return rows


def markdown(rows, data):
    lines = ["| subsystem | stage | updates | mean (ms) | median (ms) | p99 (ms) |",
             "|---|---|--:|--:|--:|--:|"]
    for kind, label, n, mean, median, p99 in rows:
        lines.append(f"| {TITLES[kind]} | {label} | {n} | {mean:.3f} | {median:.3f} | {p99:.3f} |")
    counts = []
    for kind, cols in COUNTS.items():
        for column, label in cols:
            v = data[kind].get(column, [])
            if v:
                counts.append(f"{label} {sum(v) / len(v):.2f}")
    if counts:
        lines += ["", "Mean per update: " + ", ".join(counts) + "."]
    return "\n".join(lines)


def timed_stages(kind):
    return [(c, l) for c, l in STAGES[kind] if c != "total_ms"]


def relative_time(data, kind):
    t = data[kind]["t"]
    return [x - min(t) for x in t]


def plot_stage_boxes(ax, data, kind):
    stages = timed_stages(kind)
    ax.boxplot([data[kind][c] for c, _ in stages], labels=[l for _, l in stages], showfliers=False)
    ax.set_title(f"{TITLES[kind]}: per-stage thread CPU time ({len(data[kind]['total_ms'])} updates)")
    ax.set_ylabel("ms")
    ax.tick_params(axis="x", labelrotation=35)
    ax.grid(True, axis="y", alpha=0.3)


def plot_stage_timeline(ax, data, kind):
    t = relative_time(data, kind)
    order = sorted(range(len(t)), key=t.__getitem__)
    stages = timed_stages(kind)
    ax.stackplot([t[i] for i in order], *[[data[kind][c][i] for i in order] for c, _ in stages],
                 labels=[l for _, l in stages])
    ax.set_title(f"{TITLES[kind]}: stage times per update")
    ax.set_ylabel("ms")
    ax.legend(loc="upper right", fontsize=7, ncol=2)


def plot_counts(ax, data, kind):
    t = relative_time(data, kind)
    for column, label in COUNTS[kind]:
        ax.plot(t, data[kind][column], ".", ms=2, label=label)
    ax.set_title(f"{TITLES[kind]}: features per update")
    ax.set_yscale("symlog")
    ax.legend(loc="upper right", fontsize=7)


def plot(data, out_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    out_dir.mkdir(parents=True, exist_ok=True)
    kinds = [k for k in STAGES if data[k].get("total_ms")]
    if not kinds:
        raise StatsError("no updates to plot")
    figures = (("runtime_stages.png", plot_stage_boxes, (6.5 * len(kinds), 4.2), True),
               ("runtime_timeline.png", plot_stage_timeline, (10, 3.4 * len(kinds)), False),
               ("runtime_counts.png", plot_counts, (10, 3.0 * len(kinds)), False))
    for name, draw, size, side_by_side in figures:
        rows, cols = (1, len(kinds)) if side_by_side else (len(kinds), 1)
        fig, axes = plt.subplots(rows, cols, figsize=size, squeeze=False)
        for ax, kind in zip(axes.flat, kinds):
            draw(ax, data, kind)
            if not side_by_side:
                ax.set_xlabel("time since the first update (s)")
        fig.tight_layout()
        fig.savefig(out_dir / name, dpi=110)
        plt.close(fig)


def main():
    p = argparse.ArgumentParser(description="per-stage runtime of licd runs from lic-replay --stats-out files")
    p.add_argument("stats", nargs="+", type=pathlib.Path, help="STATS.csv file(s)")
    p.add_argument("--plots", type=pathlib.Path, help="write the runtime PNGs to this directory")
    p.add_argument("--markdown", type=pathlib.Path, help="also write the table to this file")
    args = p.parse_args()
    try:
        data = read_stats(args.stats)
        rows = summary(data)
        if not rows:
            raise StatsError("no updates in " + ", ".join(map(str, args.stats)))
        text = markdown(rows, data)
        print(text)
        if args.markdown:
            args.markdown.write_text(text + "\n")
        if args.plots:
            plot(data, args.plots)
            print(f"plots written to {args.plots}")
    except (OSError, StatsError) as e:
        print(f"runtime_report: error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
