#!/usr/bin/env python3
"""Plots of a lic-eval run: turns the CSV files lic-eval writes with --plots into PNG files.

usage: plot_eval.py [--summary OUT_DIR] RUN_DIR [RUN_DIR ...]

Every RUN_DIR (written by lic-eval) gets:
  trajectory_topview.png      estimate (aligned) against ground truth, seen from above
  position_error.png          position error per axis over time (+-3 sigma when COV.txt given)
  orientation_error.png       orientation error per axis over time (+-3 sigma when COV.txt given)
  nees.png                    orientation and position NEES over time (when COV.txt given)
  rpe.png                     relative pose error per segment length (box plots)
  calibration_<sensor>.png    calibration errors with 3-sigma bounds (when CALIB.txt given)
With --summary, OUT_DIR also gets runs_summary.png (ATE and NEES per run),
nees_all_runs.png (NEES of every run over time) and calibration_<sensor>_all_runs.png (every
run's calibration errors with their 3-sigma bounds, like the paper's degenerate-motion figure).
Uses Debian's python3-matplotlib (Agg backend, no display needed).
"""
import argparse
import glob
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# Two-sided 95 % interval of a single chi-square(3) sample: where a consistent NEES lies.
CHI2_3_95 = (0.2158, 9.3484)
AXES = ("x", "y", "z")
COLORS = ("tab:red", "tab:green", "tab:blue")


def chi2_mean_interval(dof, runs, z=1.959964):
    """95 % interval of the mean of `runs` chi-square(dof) samples, i.e. chi2(dof*runs)/runs
    (Wilson-Hilferty approximation: within 1 % for dof*runs >= 30, 16 % low at 3; no SciPy)."""
    k = dof * runs
    h = 2.0 / (9.0 * k)
    return tuple(k * (1.0 - h + s * z * np.sqrt(h)) ** 3 / runs for s in (-1.0, 1.0))


def read_csv(path):
    """Columns of a CSV file by header name, or None when the file is absent or empty."""
    if not os.path.exists(path):
        return None
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [line.strip().split(",") for line in f if line.strip()]
    if not rows:
        return None
    columns = {}
    for k, name in enumerate(header):
        values = [float(r[k]) if k < len(r) and r[k] != "" else np.nan for r in rows]
        columns[name] = np.array(values)
    return columns


def read_summary(run_dir):
    summary = {}
    path = os.path.join(run_dir, "summary.txt")
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                if "=" in line:
                    key, value = line.strip().split("=", 1)
                    summary[key] = value
    return summary


def relative_time(columns, t0):
    return columns["t"] - t0


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print("wrote", path)


def plot_trajectory(run_dir, summary, traj):
    fig, ax = plt.subplots(figsize=(7, 6.5))
    ax.plot(traj["gt_x"], traj["gt_y"], color="black", lw=1.5, label="ground truth")
    ax.plot(traj["est_x"], traj["est_y"], color="tab:orange", lw=1.2, ls="--",
            label="estimate (%s aligned)" % summary.get("ate_align", "?"))
    ax.plot(traj["gt_x"][0], traj["gt_y"][0], "o", color="tab:green", ms=8, label="start")
    ax.plot(traj["gt_x"][-1], traj["gt_y"][-1], "s", color="tab:red", ms=8, label="end")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    ax.set_title("%s: trajectory, top view\nATE %.4f m, %.3f deg" % (
        summary.get("name", ""), float(summary.get("ate_position_m", "nan")),
        float(summary.get("ate_orientation_deg", "nan"))))
    save(fig, os.path.join(run_dir, "trajectory_topview.png"))


def plot_error_axes(run_dir, summary, err, t0, kind):
    """kind: 'position' (m) or 'orientation' (deg)."""
    prefix, sigma_prefix, unit, scale = (("dp_", "sp_", "cm", 100.0) if kind == "position"
                                         else ("dth_", "sth_", "deg", 1.0))
    suffix = "" if kind == "position" else "_deg"
    t = relative_time(err, t0)
    has_sigma = not np.all(np.isnan(err[sigma_prefix + "x" + suffix]))
    fig, axes = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True)
    for k, (axis, color) in enumerate(zip(AXES, COLORS)):
        e = scale * err[prefix + axis + suffix]
        ax = axes[k]
        ax.plot(t, e, color=color, lw=1.0, label="error %s" % axis)
        if has_sigma:
            s = 3.0 * scale * err[sigma_prefix + axis + suffix]
            ax.plot(t, s, color="black", lw=0.8, ls="--", label="±3σ")
            ax.plot(t, -s, color="black", lw=0.8, ls="--")
        ax.axhline(0.0, color="gray", lw=0.5)
        ax.set_ylabel("%s [%s]" % (axis, unit))
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time since start [s]")
    frame = "world frame G" if kind == "position" else "body frame I, R = R̂·Exp(δθ)"
    alignment = summary.get("nees_align" if has_sigma else "ate_align", "?")
    axes[0].set_title("%s: %s error (true − estimate, %s, %s aligned)" % (
        summary.get("name", ""), kind, frame, alignment))
    save(fig, os.path.join(run_dir, "%s_error.png" % kind))


def plot_nees(run_dir, summary, nees, t0):
    t = relative_time(nees, t0)
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    for ax, key, label in ((axes[0], "orientation", "orientation"),
                           (axes[1], "position", "position")):
        values = nees[key]
        ax.semilogy(t, values, color="tab:blue", lw=0.8, label="NEES per update")
        ax.axhline(3.0, color="black", lw=1.2, label="ideal (3)")
        ax.axhspan(CHI2_3_95[0], CHI2_3_95[1], color="tab:green", alpha=0.12,
                   label="95 % of χ²(3)")
        ax.axhline(np.mean(values), color="tab:red", lw=1.2, ls="--",
                   label="mean %.2f" % np.mean(values))
        ax.set_ylabel("%s NEES [-]" % label)
        # Near-zero NEES at the exactly aligned first pose would squash the interesting decades.
        ax.set_ylim(bottom=max(1e-2, 0.5 * np.nanpercentile(values, 1)))
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time since start [s]")
    axes[0].set_title("%s: NEES over time (3 dof each, %s aligned)" % (
        summary.get("name", ""), summary.get("nees_align", "?")))
    save(fig, os.path.join(run_dir, "nees.png"))


def plot_rpe(run_dir, summary, rpe):
    lengths = sorted(set(rpe["length_m"]))
    groups_t = [rpe["translation_m"][rpe["length_m"] == L] for L in lengths]
    groups_r = [rpe["rotation_deg"][rpe["length_m"] == L] for L in lengths]
    labels = ["%.3g" % L for L in lengths]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5))
    axes[0].boxplot(groups_t, labels=labels, showfliers=False)
    axes[0].set_ylabel("translation error [m]")
    axes[1].boxplot(groups_r, labels=labels, showfliers=False)
    axes[1].set_ylabel("rotation error [deg]")
    for ax in axes:
        ax.set_xlabel("distance travelled [m]")
        ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle("%s: relative pose error" % summary.get("name", ""))
    save(fig, os.path.join(run_dir, "rpe.png"))


CALIB_PANELS = ([("dth_%s_deg" % a, "sth_%s_deg" % a, "rotation δθ_%s [deg]" % a) for a in AXES]
                + [("dp_%s_mm" % a, "sp_%s_mm" % a, "translation %s [mm]" % a) for a in AXES]
                + [("dt_ms", "sdt_ms", "time offset [ms]")])


def plot_calibration(run_dir, summary, calib, sensor, t0):
    t = relative_time(calib, t0)
    frame = "C" if sensor.startswith("cam") else "L"
    panels = CALIB_PANELS
    fig, axes = plt.subplots(3, 3, figsize=(12, 8), sharex=True)
    for k, (key, sigma_key, label) in enumerate(panels):
        ax = axes[k // 3][k % 3]
        ax.plot(t, calib[key], color=COLORS[k % 3], lw=1.0, label="error")
        ax.plot(t, 3.0 * calib[sigma_key], color="black", lw=0.8, ls="--", label="±3σ")
        ax.plot(t, -3.0 * calib[sigma_key], color="black", lw=0.8, ls="--")
        ax.axhline(0.0, color="gray", lw=0.5)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        if k == 0:
            ax.legend(loc="upper right", fontsize=8)
    axes[2][1].axis("off")
    axes[2][2].axis("off")
    for ax in (axes[2][0], axes[1][1], axes[1][2]):
        ax.set_xlabel("time since start [s]")
        ax.xaxis.set_tick_params(labelbottom=True)
    fig.suptitle("%s: %s-IMU calibration error (true − estimate) with 3σ bounds\n"
                 "R_%stoI = R̂·Exp(δθ) (δθ in %s), p_Iin%s, dt_%stoI" % (
                     summary.get("name", ""), sensor, frame, frame, frame, frame))
    save(fig, os.path.join(run_dir, "calibration_%s.png" % sensor))


def plot_run(run_dir):
    summary = read_summary(run_dir)
    traj = read_csv(os.path.join(run_dir, "trajectory.csv"))
    if traj is None:
        raise RuntimeError("%s: no trajectory.csv (not a lic-eval plot directory)" % run_dir)
    t0 = traj["t"][0]
    plot_trajectory(run_dir, summary, traj)
    err = read_csv(os.path.join(run_dir, "errors.csv"))
    if err is not None:
        plot_error_axes(run_dir, summary, err, t0, "position")
        plot_error_axes(run_dir, summary, err, t0, "orientation")
    nees = read_csv(os.path.join(run_dir, "nees.csv"))
    if nees is not None:
        plot_nees(run_dir, summary, nees, t0)
    rpe = read_csv(os.path.join(run_dir, "rpe.csv"))
    if rpe is not None:
        plot_rpe(run_dir, summary, rpe)
    for path in sorted(glob.glob(os.path.join(run_dir, "calib_*.csv"))):
        calib = read_csv(path)
        if calib is not None:
            sensor = os.path.basename(path)[len("calib_"):-len(".csv")]
            plot_calibration(run_dir, summary, calib, sensor, t0)
    return summary, nees, t0


def plot_calibration_all_runs(out_dir, run_dirs, sensor):
    """Every run's calibration error (solid) and its ±3σ (dashed, same colour) per component."""
    fig, axes = plt.subplots(3, 3, figsize=(12, 8), sharex=True)
    count = 0
    for k, run_dir in enumerate(run_dirs):
        calib = read_csv(os.path.join(run_dir, "calib_%s.csv" % sensor))
        if calib is None:
            continue
        count += 1
        t = calib["t"] - calib["t"][0]
        color = plt.cm.tab10(k % 10)
        for i, (key, sigma_key, label) in enumerate(CALIB_PANELS):
            ax = axes[i // 3][i % 3]
            ax.plot(t, calib[key], color=color, lw=0.9)
            ax.plot(t, 3.0 * calib[sigma_key], color=color, lw=0.6, ls="--")
            ax.plot(t, -3.0 * calib[sigma_key], color=color, lw=0.6, ls="--")
            ax.set_ylabel(label)
    for ax in axes.flat:
        ax.axhline(0.0, color="gray", lw=0.5)
        ax.grid(True, alpha=0.3)
    axes[2][1].axis("off")
    axes[2][2].axis("off")
    for ax in (axes[2][0], axes[1][1], axes[1][2]):
        ax.set_xlabel("time since the first estimate [s]")
        ax.xaxis.set_tick_params(labelbottom=True)
    fig.suptitle("%s-IMU calibration error (true − estimate, solid) and ±3σ (dashed), %d runs" % (sensor, count))
    save(fig, os.path.join(out_dir, "calibration_%s_all_runs.png" % sensor))


def plot_summary(out_dir, runs):
    names = [s.get("name", os.path.basename(d)) for d, s, _, _ in runs]
    x = np.arange(len(runs))
    ate_m = [float(s.get("ate_position_m", "nan")) for _, s, _, _ in runs]
    ate_deg = [float(s.get("ate_orientation_deg", "nan")) for _, s, _, _ in runs]
    nees_o = [float(s.get("nees_orientation", "nan")) for _, s, _, _ in runs]
    nees_p = [float(s.get("nees_position", "nan")) for _, s, _, _ in runs]
    fig, axes = plt.subplots(3, 1, figsize=(max(7, 0.6 * len(runs) + 3), 9), sharex=True)
    axes[0].bar(x, ate_m, color="tab:blue")
    axes[0].axhline(np.nanmean(ate_m), color="black", ls="--", label="mean %.4f m" % np.nanmean(ate_m))
    axes[0].set_ylabel("ATE position [m]")
    axes[1].bar(x, ate_deg, color="tab:orange")
    axes[1].axhline(np.nanmean(ate_deg), color="black", ls="--",
                    label="mean %.3f deg" % np.nanmean(ate_deg))
    axes[1].set_ylabel("ATE orientation [deg]")
    axes[2].bar(x - 0.2, nees_o, width=0.4, color="tab:purple", label="orientation")
    axes[2].bar(x + 0.2, nees_p, width=0.4, color="tab:green", label="position")
    axes[2].axhline(3.0, color="black", lw=1.2, label="ideal (3)")
    axes[2].set_ylabel("mean NEES [-]")
    axes[2].set_xticks(x)
    axes[2].set_xticklabels(names, rotation=45, ha="right")
    axes[2].set_xlabel("run")
    for ax in axes:
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[0].set_title("%d runs: ATE and NEES per run" % len(runs))
    save(fig, os.path.join(out_dir, "runs_summary.png"))

    run_dirs = [d for d, _, _, _ in runs]
    sensors = sorted({os.path.basename(p)[len("calib_"):-len(".csv")]
                      for d in run_dirs for p in glob.glob(os.path.join(d, "calib_*.csv"))})
    for sensor in sensors:
        plot_calibration_all_runs(out_dir, run_dirs, sensor)

    with_nees = [(s, n, t0) for _, s, n, t0 in runs if n is not None]
    if not with_nees:
        return
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    runs_count = len(with_nees)
    band = chi2_mean_interval(3, runs_count)
    for ax, key in ((axes[0], "orientation"), (axes[1], "position")):
        grid = with_nees[0][1]["t"] - with_nees[0][2]
        for s, n, t0 in with_nees:
            ax.semilogy(n["t"] - t0, n[key], lw=0.5, alpha=0.35, label=s.get("name", ""))
        # Monte-Carlo average at every time (runs interpolated onto the first run's stamps):
        # for a consistent filter it stays inside the 95 % interval of chi2(3N)/N.
        average = np.mean([np.interp(grid, n["t"] - t0, n[key]) for _, n, t0 in with_nees], axis=0)
        ax.semilogy(grid, average, color="black", lw=1.3, label="average of %d runs" % runs_count)
        ax.axhline(3.0, color="tab:red", lw=1.0, ls="--", label="ideal (3)")
        ax.axhspan(band[0], band[1], color="tab:green", alpha=0.15,
                   label="95 %% of χ²(%d)/%d" % (3 * runs_count, runs_count))
        ax.set_ylabel("%s NEES [-]" % key)
        ax.set_ylim(bottom=max(1e-2, 0.5 * np.nanpercentile(average, 1)))
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=7, ncol=2)
    axes[-1].set_xlabel("time since start [s]")
    axes[0].set_title("NEES over time, %d runs (%s aligned)" % (
        runs_count, with_nees[0][0].get("nees_align", "?")))
    save(fig, os.path.join(out_dir, "nees_all_runs.png"))


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--summary", help="directory for the multi-run summary plots")
    parser.add_argument("run_dirs", nargs="+", help="directories written by lic-eval --plots")
    args = parser.parse_args(argv)
    runs = []
    for run_dir in args.run_dirs:
        summary, nees, t0 = plot_run(run_dir)
        runs.append((run_dir, summary, nees, t0))
    if args.summary:
        os.makedirs(args.summary, exist_ok=True)
        plot_summary(args.summary, runs)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except Exception as error:  # a clear message instead of a traceback for bad inputs
        print("plot_eval.py: error: %s" % error, file=sys.stderr)
        sys.exit(1)
