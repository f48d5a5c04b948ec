#!/usr/bin/env python3
"""End-to-end corridor run (issue 5: "LI may drift along the corridor but never produces NaN
or an exception; LIC stays accurate"): lic-sim corridor world on the TUM-VI corridor motion
(30 s, seed 2: the seed that diverged before the coplanar planes and the iterated camera
update, docs/lidar.md) -> lic-replay imu,camera,lidar and imu,lidar -> lic-eval.

usage: e2e_corridor.py LIC_SIM LIC_REPLAY LIC_EVAL WORKDIR TRAJECTORY
Exits 77 (skipped) when the trajectory file (../shared/data) is absent.
"""
import json
import math
import pathlib
import shutil
import subprocess
import sys


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")
    return r


def replay_and_eval(replay, lic_eval, rec, out, sensors):
    out.mkdir(parents=True)
    r = run([replay, "--config", str(rec / "estimator.yaml"), "--recording", str(rec),
             "--sensors", sensors, "--trajectory-out", str(out / "EST.txt"),
             "--covariance-out", str(out / "COV.txt")])
    print(r.stderr)
    for line in (out / "EST.txt").read_text().splitlines():
        if line and not line.startswith("#") and not all(math.isfinite(float(v)) for v in line.split()):
            sys.exit(f"{sensors}: non-finite pose: {line}")
    run([lic_eval, "--groundtruth", str(rec / "groundtruth.txt"), "--estimate", str(out / "EST.txt"),
         "--covariance", str(out / "COV.txt"), "--json", str(out / "eval.json")])
    return r.stderr, json.loads((out / "eval.json").read_text())["runs"][0]


def main():
    sim, replay, lic_eval, work, trajectory = sys.argv[1:6]
    if not pathlib.Path(trajectory).is_file():
        print(f"skipped: {trajectory} not found (../shared/data)")
        sys.exit(77)
    work = pathlib.Path(work)
    shutil.rmtree(work, ignore_errors=True)
    rec = work / "rec"
    run([sim, "--out", str(rec), "--world", "corridor", "--trajectory", trajectory, "--duration", "30",
         "--lidar-rpm", "420", "--seed", "2", "--image-format", "pgm"])
    _, lic = replay_and_eval(replay, lic_eval, rec, work / "lic", "imu,camera,lidar")
    log, li = replay_and_eval(replay, lic_eval, rec, work / "li", "imu,lidar")
    ate, nees = lic["ate"], lic["nees"]
    print(f"LIC: {ate['position_rmse_m']:.4f} m, {ate['orientation_rmse_deg']:.3f} deg, NEES "
          f"{nees['orientation']:.2f} / {nees['position']:.2f}; LI {li['ate']['position_rmse_m']:.2f} m")
    failures = []
    # Measured 0.121 m / 0.213 deg, NEES 1.31 / 1.41 (before: 35.7 m, diverged).
    if not ate["position_rmse_m"] < 0.25:
        failures.append(f"LIC position ATE {ate['position_rmse_m']:.3f} m >= 0.25")
    if not ate["orientation_rmse_deg"] < 0.5:
        failures.append(f"LIC orientation ATE {ate['orientation_rmse_deg']:.3f} deg >= 0.5")
    if not (nees["orientation"] < 10 and nees["position"] < 10):
        failures.append(f"LIC NEES {nees['orientation']:.2f} / {nees['position']:.2f} >= 10")
    # LI drifts along the axis (measured 10.5 m) but every scan is processed and stays finite.
    scans = int(log.split(" scans (")[1].split()[0]) if " scans (" in log else 0
    if scans < 180:
        failures.append(f"LI processed {scans} scans")
    if failures:
        sys.exit("\n".join(failures))


if __name__ == "__main__":
    main()
