#!/usr/bin/python3
"""calib-convergence: per-axis LiDAR-IMU calibration errors and 3-sigma of lic-replay runs (the
paper's degenerate-motion figure as numbers, docs/evaluation.md "Degenerate motion").

  calib_convergence.py RUN_DIR [RUN_DIR ...] [--markdown FILE]

RUN_DIR holds CALIB.txt (lic-replay --calibration-out) and calibration.yaml (the truth), as the
Monte-Carlo runner's OUT/<row>/seedNN/ do. Per run and component (rotation x y z of R_ItoL in
mrad, p_IinL x y z in mm, dt_LtoI in ms): the initial and final error (true - estimate), the
final 3-sigma and sigma final / prior. A component "converges" when its sigma fell below
CONVERGED_RATIO of the prior and the final error is inside 3 sigma.
"""
import argparse
import math
import pathlib
import sys

import numpy as np
import yaml

COMPONENTS = ["rot x", "rot y", "rot z", "p x", "p y", "p z", "dt"]
UNITS = [1e3, 1e3, 1e3, 1e3, 1e3, 1e3, 1e3]  # mrad, mm, ms
CONVERGED_RATIO = 0.97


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
    """CALIB.txt rows of lidar0: t, quaternion R_ItoL, p_IinL, dt_LtoI, then the 7 sigmas."""
    rows = []
    for line in calib_file.read_text().splitlines():
        f = line.split()
        if f and not line.startswith("#") and f[1] == "lidar0":
            rows.append([float(f[0])] + [float(x) for x in f[2:]])
    return rows


def errors(sample, truth):
    """true - estimate in the CALIB.txt conventions (docs/evaluation.md); sample without t."""
    R_ItoL_true = np.array(truth["R_ItoL"], dtype=float).reshape(3, 3)
    d_theta = so3_log(quat_to_R(*sample[0:4]) @ R_ItoL_true.T)
    d_p = np.array(truth["p_IinL"], dtype=float) - np.array(sample[4:7])
    return np.concatenate([d_theta, d_p, [float(truth["dt_LtoI"]) - sample[7]]])


def summarize(run_dir):
    truth = yaml.safe_load((run_dir / "calibration.yaml").read_text())["lidar0"]
    samples = lidar_samples(run_dir / "CALIB.txt")
    if len(samples) < 2:
        raise ValueError(f"{run_dir}: fewer than 2 LiDAR calibration samples in CALIB.txt")
    first, last = samples[0][1:], samples[-1][1:]
    prior, final = np.array(first[8:15]), np.array(last[8:15])
    e0, e = errors(first, truth), errors(last, truth)
    comps = []
    for k, name in enumerate(COMPONENTS):
        ratio = final[k] / prior[k]
        comps.append({"component": name, "initial_error": e0[k], "final_error": e[k], "final_3sigma": 3 * final[k],
                      "sigma_ratio": ratio, "converged": bool(ratio < CONVERGED_RATIO and abs(e[k]) < 3 * final[k])})
    return {"run": run_dir.name, "duration_s": samples[-1][0] - samples[0][0], "components": comps}


def markdown(summaries):
    head = "| run | " + " | ".join(f"{c}" for c in COMPONENTS) + " |"
    lines = ["Final error / final 3σ (rotation mrad, translation mm, time offset ms); σ final/prior in "
             "brackets; ✓ converged (σ < 0.97 prior and error inside 3σ). Last column: the initial "
             "(perturbed) errors of the components that did not converge.", "",
             head + " initial error, not converged |", "|---|" + "--:|" * (len(COMPONENTS) + 1)]
    for s in summaries:
        cells = []
        for k, c in enumerate(s["components"]):
            u = UNITS[k]
            cells.append(f"{c['final_error'] * u:+.2f} / {c['final_3sigma'] * u:.2f} ({c['sigma_ratio']:.2f})"
                         + (" ✓" if c["converged"] else ""))
        initial = ", ".join(f"{c['component']} {c['initial_error'] * UNITS[k]:+.2f}"
                            for k, c in enumerate(s["components"]) if not c["converged"])
        lines.append(f"| {s['run']} | " + " | ".join(cells) + f" | {initial or '–'} |")
    n = len(summaries)
    counts = [sum(s["components"][k]["converged"] for s in summaries) for k in range(len(COMPONENTS))]
    lines.append("| converged | " + " | ".join(f"{c}/{n}" for c in counts) + " | |")
    return "\n".join(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("runs", nargs="+", type=pathlib.Path)
    p.add_argument("--markdown", type=pathlib.Path, help="also write the table here")
    args = p.parse_args()
    try:
        summaries = [summarize(r) for r in args.runs]
    except (OSError, ValueError, KeyError, IndexError, yaml.YAMLError) as e:
        print(f"calib-convergence: error: {e}", file=sys.stderr)
        return 1
    text = markdown(summaries)
    print(text)
    if args.markdown:
        args.markdown.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
