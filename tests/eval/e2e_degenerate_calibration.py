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
import pathlib
import subprocess
import sys

import numpy as np
import yaml

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "tools/montecarlo"))
# CONVERGED_RATIO: final sigma / prior sigma of an observable component, at most
from calib_convergence import COMPONENTS, CONVERGED_RATIO, errors, lidar_samples  # noqa: E402

STILL_FALLING_RATIO = 0.99  # final sigma / sigma at half time of an observable component: at most
UNOBSERVABLE_RATIO = 0.99   # final sigma / prior sigma of p_IinL.z: at least
failures = []


def check(condition, message):
    print(("ok:   " if condition else "FAIL: ") + message)
    if not condition:
        failures.append(message)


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
        samples = [row[1:] for row in lidar_samples(run / "CALIB.txt")]  # without t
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
