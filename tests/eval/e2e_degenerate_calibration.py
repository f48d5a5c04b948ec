#!/usr/bin/python3
"""Degenerate motion end to end (paper Sec. V-VI): yaw-only V1_01 motion, LiDAR-inertial, online
LiDAR-IMU calibration from perturbed initial values (lic_montecarlo.py --yaw-only --configs
LI_bad_w_calib). Every LiDAR-IMU calibration component must converge - its 1-sigma falls below
the prior and is still falling in the second half of the run, the final error is inside 3 sigma -
except the z translation, which gains no information at all (its sigma stays at the prior):
rotation about the fixed vertical axis leaves p_IinL.z unobservable. The rotation about that
axis is observable only through the translational motion and converges slowly (4 % in 33 s of
V1_01, against 40-96 % for the other components), hence the mild thresholds.

  e2e_degenerate_calibration.py SOURCE_DIR BIN_DIR OUT_DIR TRAJECTORY SEEDS DURATION_S
"""
import math
import pathlib
import subprocess
import sys

import numpy as np
import yaml

COMPONENTS = ["rot x", "rot y", "rot z", "p x", "p y", "p z", "dt"]
CONVERGED_RATIO = 0.97     # final sigma / prior sigma of an observable component: at most
STILL_FALLING_RATIO = 0.99  # final sigma / sigma at half time of an observable component: at most
UNOBSERVABLE_RATIO = 0.99   # final sigma / prior sigma of p_IinL.z: at least
failures = []


def check(condition, message):
    print(("ok:   " if condition else "FAIL: ") + message)
    if not condition:
        failures.append(message)


def so3_log(R):
    c = max(-1.0, min(1.0, (np.trace(R) - 1.0) / 2.0))
    angle = math.acos(c)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return 0.5 * w if angle < 1e-9 else angle / (2.0 * math.sin(angle)) * w


def quat_to_R(qx, qy, qz, qw):
    x, y, z, w = np.array([qx, qy, qz, qw]) / np.linalg.norm([qx, qy, qz, qw])
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def lidar_samples(calib_file):
    rows = []
    for line in calib_file.read_text().splitlines():
        f = line.split()
        if f and not line.startswith("#") and f[1] == "lidar0":
            rows.append([float(x) for x in f[2:]])
    return rows


def errors(sample, truth):
    """true - estimate in the CALIB.txt conventions (docs/evaluation.md)."""
    R_ItoL_true = np.array(truth["R_ItoL"], dtype=float).reshape(3, 3)
    d_theta = so3_log(quat_to_R(*sample[0:4]) @ R_ItoL_true.T)
    d_p = np.array(truth["p_IinL"], dtype=float) - np.array(sample[4:7])
    return np.concatenate([d_theta, d_p, [float(truth["dt_LtoI"]) - sample[7]]])


def main():
    source, build, out, trajectory = (pathlib.Path(a) for a in sys.argv[1:5])
    seeds, duration = int(sys.argv[5]), float(sys.argv[6])
    if not trajectory.exists():
        print(f"SKIP: {trajectory} absent (LICD_SHARED_DATA_DIR)")
        return 0
    cmd = ["/usr/bin/python3", str(source / "tools/montecarlo/lic_montecarlo.py"), "--bin", str(build),
           "--out", str(out), "--seeds", str(seeds), "--duration", str(duration), "--yaw-only",
           "--configs", "LI_bad_w_calib", "--trajectory", str(trajectory)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    print(r.stdout, r.stderr)
    if r.returncode != 0:
        print("FAIL: runner exited with", r.returncode)
        return 1
    for seed in range(1, seeds + 1):
        run = out / f"LI_bad_w_calib/seed{seed:02d}"
        truth = yaml.safe_load((run / "calibration.yaml").read_text())["lidar0"]
        samples = lidar_samples(run / "CALIB.txt")
        check(len(samples) > 20, f"seed {seed}: {len(samples)} LiDAR calibration samples")
        if len(samples) < 2:
            continue
        prior, final = np.array(samples[0][8:15]), np.array(samples[-1][8:15])
        half = np.array(samples[len(samples) // 2][8:15])
        e0, e = errors(samples[0], truth), errors(samples[-1], truth)
        check(np.all(np.abs(e0) > 0) and np.any(np.abs(e0) > 0.3 * prior), f"seed {seed}: starts perturbed {e0}")
        for k, name in enumerate(COMPONENTS):
            ratio = final[k] / prior[k]
            if name == "p z":
                check(ratio > UNOBSERVABLE_RATIO, f"seed {seed}: {name} unobservable, sigma {prior[k]:.3g} -> "
                      f"{final[k]:.3g} (ratio {ratio:.4f} > {UNOBSERVABLE_RATIO})")
            else:
                check(ratio < CONVERGED_RATIO and final[k] < STILL_FALLING_RATIO * half[k],
                      f"seed {seed}: {name} converges, sigma {prior[k]:.3g} -> {half[k]:.3g} -> {final[k]:.3g} "
                      f"(ratio {ratio:.3f} < {CONVERGED_RATIO}, {final[k] / half[k]:.3f} < {STILL_FALLING_RATIO})")
                check(abs(e[k]) < 3.0 * final[k], f"seed {seed}: {name} final error {e[k]:.3g} within 3 sigma "
                      f"{3 * final[k]:.3g}")
    print(f"{len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
