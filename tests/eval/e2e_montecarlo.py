#!/usr/bin/python3
"""End-to-end checks of the Monte-Carlo runner (tools/montecarlo/lic_montecarlo.py) and of the
runtime statistics (lic-replay --stats-out, tools/eval/runtime_report.py).

  e2e_montecarlo.py table   SOURCE_DIR BIN_DIR OUT_DIR TRAJECTORY   runs a tiny table (2 seeds x 12 s)
  e2e_montecarlo.py runtime SOURCE_DIR BIN_DIR OUT_DIR              checks STATS.csv of that run
"""
import csv
import json
import math
import pathlib
import statistics
import subprocess
import sys

import yaml

ROWS = ["true w/ calib", "bad w/ calib", "bad w/o calib", "true w/o calib", "IC true w/o calib",
        "LI true w/ calib"]
STAGE_COLUMNS = ["propagation_ms", "deskew_ms", "extraction_ms", "plane_tracking_ms", "msckf_plane_ms",
                 "slam_plane_ms", "visual_tracking_ms", "msckf_point_ms", "slam_point_ms", "marginalization_ms"]
failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message)


def calibration(config, section, keys):
    c = config[section]["calibration"]
    return [float(x) for k in keys for x in (c[k] if isinstance(c[k], list) else [c[k]])]


def check_table(source, build, out, trajectory):
    if not trajectory.exists():
        print(f"SKIP: {trajectory} absent (LICD_SHARED_DATA_DIR)")
        return 0
    cmd = ["/usr/bin/python3", str(source / "tools/montecarlo/lic_montecarlo.py"), "--bin", str(build),
           "--out", str(out), "--seeds", "2", "--duration", "12", "--jobs", "2", "--trajectory", str(trajectory),
           "--results", str(out / "results.md")]
    r = subprocess.run(cmd, capture_output=True, text=True)
    print(r.stdout, r.stderr)
    check(r.returncode == 0, f"runner exited with {r.returncode}")
    if r.returncode != 0:
        return 1
    rows = json.loads((out / "table.json").read_text())
    check([row["name"] for row in rows] == ROWS, "the six rows of the paper's table, in its order")
    for row in rows:
        check(row["runs"] == 2, f"{row['name']}: 2 runs averaged")
        for key in ("ate_deg", "ate_m", "nees_ori", "nees_pos"):
            check(math.isfinite(row[key]) and row[key] > 0, f"{row['name']}: {key} = {row[key]} finite, > 0")
        check(row["ate_m"] < 1.0, f"{row['name']}: ATE {row['ate_m']} m below 1 m on 12 s")
        has_lidar = not row["name"].startswith("IC")
        planes_finite = math.isfinite(row["msckf_planes"]) and math.isfinite(row["slam_planes"])
        check(planes_finite == has_lidar, f"{row['name']}: plane counts exist exactly with the LiDAR")
        if has_lidar:
            check(row["msckf_planes"] > 1.0, f"{row['name']}: {row['msckf_planes']} MSCKF planes per scan")
    report = (out / "results.md").read_text()
    for name in ROWS:
        check(f"| {name} |" in report, f"results.md has the row {name}")
    check("0.118" in report and "commit: `" in report, "results.md has the paper's numbers and the commit")
    check("| LiDAR-IMU | plane tracking |" in report, "results.md has the runtime table")

    # The derived configurations: "true" = calibration_true.yaml, "bad" = lic-sim's perturbed
    # estimator.yaml, "w/o calib" = estimation switched off; nothing else changes.
    sim = yaml.safe_load((out / "sim/seed01/estimator.yaml").read_text())
    truth = yaml.safe_load((out / "sim/seed01/calibration_true.yaml").read_text())
    lidar_keys = ("R_LtoI", "p_IinL", "dt_LtoI")
    true_lidar = [float(x) for k in lidar_keys for x in (truth["lidar0"][k] if isinstance(truth["lidar0"][k], list)
                                                         else [truth["lidar0"][k]])]
    bad_lidar = calibration(sim, "lidar", lidar_keys)
    check(max(abs(a - b) for a, b in zip(true_lidar, bad_lidar)) > 1e-4, "lic-sim perturbed the LiDAR calibration")
    for name, expect, online in (("true_w_calib", true_lidar, True), ("bad_wo_calib", bad_lidar, False),
                                 ("LI_true_w_calib", true_lidar, True)):
        cfg = yaml.safe_load((out / name / "seed01/estimator.yaml").read_text())
        got = calibration(cfg, "lidar", lidar_keys)
        check(max(abs(a - b) for a, b in zip(got, expect)) < 1e-12, f"{name}: LiDAR calibration")
        for section in ("camera", "lidar"):
            c = cfg[section]["calibration"]
            check(c["estimate_extrinsics"] == online and c["estimate_time_offset"] == online,
                  f"{name}: {section} online calibration {online}")
        check(cfg["imu"] == sim["imu"], f"{name}: IMU noise unchanged")
    return 0


def read_stats(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def check_runtime(source, out):
    run = out / "true_w_calib/seed01"
    if not (run / "STATS.csv").exists():
        print(f"SKIP: {run}/STATS.csv absent (the table test was skipped)")
        return 0
    rows = read_stats(run / "STATS.csv")
    est_lines = [line for line in (run / "EST.txt").read_text().splitlines() if line and not line.startswith("#")]
    check(len(rows) == len(est_lines) - 1, f"one STATS row per update after initialization "
                                           f"({len(rows)} rows, {len(est_lines)} estimates)")
    cam = [r for r in rows if r["sensor"] == "cam0"]
    lidar = [r for r in rows if r["sensor"] == "lidar0"]
    check(len(cam) > 20 and len(lidar) > 15, f"camera ({len(cam)}) and LiDAR ({len(lidar)}) rows")
    for r in rows:
        stages = [float(r[c]) for c in STAGE_COLUMNS]
        check(min(stages) >= 0.0, f"t={r['t']}: non-negative stage times")
        check(abs(sum(stages) - float(r["total_ms"])) < 1e-3 * max(1.0, float(r["total_ms"])),
              f"t={r['t']}: total = sum of the stages")
    f = lambda rs, c: [float(r[c]) for r in rs]  # noqa: E731
    # Each sensor's stages are timed where they run, and only there.
    check(sum(v > 0 for v in f(cam, "visual_tracking_ms")) > 0.9 * len(cam), "KLT time on camera rows")
    check(max(f(cam, "deskew_ms") + f(cam, "plane_tracking_ms")) == 0.0, "no LiDAR stages on camera rows")
    check(max(f(lidar, "visual_tracking_ms") + f(lidar, "msckf_point_ms")) == 0.0, "no camera stages on LiDAR rows")
    for c in ("deskew_ms", "extraction_ms", "plane_tracking_ms"):
        check(statistics.median(f(lidar, c)) > 0.0, f"LiDAR rows: {c} measured")
    check(statistics.median(f(lidar, "planar_points")) > 50, "planar points per scan")
    check(statistics.mean(f(lidar, "msckf_planes")) > 1.0, "MSCKF planes per scan")
    check(statistics.mean(f(cam, "msckf_points")) > 1.0, "MSCKF points per frame")

    plots = out / "runtime_plots"
    r = subprocess.run(["/usr/bin/python3", str(source / "tools/eval/runtime_report.py"), str(run / "STATS.csv"),
                        "--plots", str(plots)], capture_output=True, text=True)
    print(r.stdout, r.stderr)
    check(r.returncode == 0, "runtime_report.py succeeded")
    for png in ("runtime_stages.png", "runtime_timeline.png", "runtime_counts.png"):
        check((plots / png).stat().st_size > 10000 if (plots / png).exists() else False, f"{png} drawn")
    # The reported medians are those of the file.
    table = {tuple(c.strip() for c in line.split("|")[1:3]): line.split("|") for line in r.stdout.splitlines()
             if line.startswith("| ")}
    for kind, stage, rs, column in (("LiDAR-IMU", "total", lidar, "total_ms"),
                                    ("IMU-camera", "visual tracking (KLT)", cam, "visual_tracking_ms"),
                                    ("LiDAR-IMU", "plane tracking", lidar, "plane_tracking_ms")):
        cells = table.get((kind, stage))
        check(cells is not None, f"runtime table row {kind} / {stage}")
        if cells:
            check(int(cells[3]) == len(rs), f"{kind} / {stage}: update count")
            check(abs(float(cells[5]) - statistics.median(f(rs, column))) < 6e-4, f"{kind} / {stage}: median")
    bad = out / "bad_stats.csv"
    bad.write_text((run / "STATS.csv").read_text().splitlines()[0] + "\n1.0,cam0,x\n")
    r = subprocess.run(["/usr/bin/python3", str(source / "tools/eval/runtime_report.py"), str(bad)],
                       capture_output=True, text=True)
    check(r.returncode == 1 and "bad_stats.csv:2" in r.stderr, f"malformed STATS.csv rejected with its line: {r.stderr}")
    return 0


def main():
    mode, source, build, out = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3]), pathlib.Path(sys.argv[4])
    if mode == "table":
        check_table(source, build, out, pathlib.Path(sys.argv[5]))
    else:
        check_runtime(source, out)
    print(f"{len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
