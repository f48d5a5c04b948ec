#!/usr/bin/env python3
"""One configuration of the rig (issue 14): the daemon file's `extrinsics:` and `noise:` reach the
estimator in lic-replay and in `licd --replay`, and lic-replay without --sensors runs the sensors
the configuration enables.

lic-sim (room, 8 s, camera + LiDAR) writes estimator.yaml. A licd.yaml is made from it with the
calibration and noise moved into `extrinsics:` / `noise:` (the daemon's schema): the trajectory
must equal the estimator.yaml one (same numbers, other schema). Then each of the twelve values
(three extrinsics of each sensor, six noises) is changed alone, and the trajectory must change.

usage: e2e_rig_config.py LIC_SIM LIC_REPLAY LICD WORKDIR
"""
import copy
import math
import pathlib
import shutil
import subprocess
import sys

import yaml


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(map(str, cmd))} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")
    return r


def quaternion_wxyz(R):
    """Unit quaternion of a rotation matrix (rows), Hamilton, w >= 0."""
    t = R[0][0] + R[1][1] + R[2][2]
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        q = [0.25 * s, (R[2][1] - R[1][2]) / s, (R[0][2] - R[2][0]) / s, (R[1][0] - R[0][1]) / s]
    elif R[0][0] > R[1][1] and R[0][0] > R[2][2]:
        s = math.sqrt(1.0 + R[0][0] - R[1][1] - R[2][2]) * 2
        q = [(R[2][1] - R[1][2]) / s, 0.25 * s, (R[0][1] + R[1][0]) / s, (R[0][2] + R[2][0]) / s]
    elif R[1][1] > R[2][2]:
        s = math.sqrt(1.0 + R[1][1] - R[0][0] - R[2][2]) * 2
        q = [(R[0][2] - R[2][0]) / s, (R[0][1] + R[1][0]) / s, 0.25 * s, (R[1][2] + R[2][1]) / s]
    else:
        s = math.sqrt(1.0 + R[2][2] - R[0][0] - R[1][1]) * 2
        q = [(R[1][0] - R[0][1]) / s, (R[0][2] + R[2][0]) / s, (R[1][2] + R[2][1]) / s, 0.25 * s]
    if q[0] < 0:
        q = [-v for v in q]
    return q


def rig_from_estimator(est, sensor, x):
    """extrinsics.<sensor> of the daemon schema from estimator.<sensor>.calibration (removed there)."""
    calib = est[sensor]["calibration"]
    r = calib.pop(f"R_{x}toI")
    R_XtoI = [r[0:3], r[3:6], r[6:9]]
    R_ItoX = [[R_XtoI[j][i] for j in range(3)] for i in range(3)]
    return {f"q_Ito{x}_wxyz": quaternion_wxyz(R_ItoX), f"p_Iin{x}": calib.pop(f"p_Iin{x}"),
            f"dt_{x}toI": calib.pop(f"dt_{x}toI")}


def daemon_config(est_file, camera, lidar):
    est = yaml.safe_load(est_file.read_text())
    imu = est["imu"]
    noise = {"imu": {"sigma_a": imu.pop("accel_noise_density"), "sigma_g": imu.pop("gyro_noise_density"),
                     "sigma_ba": imu.pop("accel_random_walk"), "sigma_bg": imu.pop("gyro_random_walk")},
             "lidar": {"sigma_point": est["lidar"].pop("point_noise_m")},
             "camera": {"sigma_pixel": est["camera"].pop("pixel_noise_px")}}
    extrinsics = {"lidar": rig_from_estimator(est, "lidar", "L"), "camera": rig_from_estimator(est, "camera", "C")}
    return {"sensors": {"camera": {"enabled": camera}, "lidar": {"enabled": lidar}},
            "extrinsics": extrinsics, "noise": noise, "estimator": est}


def rotate_about_z(q, angle):
    """q (w,x,y,z) followed by a rotation of `angle` about z: q_z * q."""
    c, s = math.cos(angle / 2), math.sin(angle / 2)
    w, x, y, z = q
    return [c * w - s * z, c * x - s * y, c * y + s * x, c * z + s * w]


def poses(path):
    out = []
    for line in path.read_text().splitlines():
        if line and not line.startswith("#"):
            out.append([float(v) for v in line.split()])
    return out


def max_position_difference(a, b):
    if len(a) != len(b) or not a:
        return math.inf
    return max(math.dist(pa[1:4], pb[1:4]) for pa, pb in zip(a, b))


class Runner:
    def __init__(self, replay, licd, rec, work):
        self.replay, self.licd, self.rec, self.work = replay, licd, rec, work

    def lic_replay(self, name, config, sensors=None):
        cfg = self.work / f"{name}.yaml"
        cfg.write_text(yaml.safe_dump(config, sort_keys=False)) if isinstance(config, dict) else shutil.copy(config, cfg)
        est = self.work / f"{name}.txt"
        cmd = [self.replay, "--config", cfg, "--recording", self.rec, "--trajectory-out", est]
        if sensors:
            cmd += ["--sensors", sensors]
        r = run(cmd)
        return poses(est), r.stderr

    def licd_replay(self, name, config):
        cfg = self.work / f"{name}.yaml"
        cfg.write_text(yaml.safe_dump(config, sort_keys=False))
        est = self.work / f"{name}.txt"
        run([self.licd, "--config", cfg, "--replay", self.rec, "--fast", "--trajectory-out", est,
             "--status-socket", self.work / f"{name}.sock"])
        return poses(est)


def main():
    sim, replay, licd, work = sys.argv[1:5]
    work = pathlib.Path(work)
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    rec = work / "rec"
    run([sim, "--out", rec, "--world", "room", "--duration", "8", "--seed", "2", "--image-format", "pgm"])
    est_file = rec / "estimator.yaml"
    r = Runner(replay, licd, rec, work)
    failures = []

    # lic-replay's default sensors follow the configuration.
    _, err = r.lic_replay("est_default", est_file)
    if "lic-replay: sensors imu,camera,lidar" not in err:
        failures.append("estimator.yaml without --sensors: not imu,camera,lidar:\n" + err)
    li = daemon_config(est_file, camera=False, lidar=True)
    base_li, err = r.lic_replay("li_default", li)
    if "lic-replay: sensors imu,lidar" not in err:
        failures.append("licd.yaml with the camera off, without --sensors: not imu,lidar:\n" + err)

    # Same numbers in the daemon's schema: the same trajectory.
    est_li, _ = r.lic_replay("est_li", est_file, "imu,lidar")
    d = max_position_difference(base_li, est_li)
    print(f"licd.yaml vs estimator.yaml (imu,lidar): max position difference {d:.3g} m")
    if not d < 1e-6:
        failures.append(f"the daemon schema's trajectory differs from estimator.yaml's by {d} m")
    ci = daemon_config(est_file, camera=True, lidar=False)
    base_ci, _ = r.lic_replay("ci", ci)

    def changed(name, base, config, path, transform):
        c = copy.deepcopy(config)
        node = c
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = transform(node[path[-1]])
        traj, _ = r.lic_replay(name, c)
        d = max_position_difference(base, traj)
        print(f"{'.'.join(path)}: max position change {d:.3g} m")
        if not d > 1e-6:
            failures.append(f"changing {'.'.join(path)} left the trajectory unchanged")

    shift = lambda p: [v + 0.05 for v in p]
    later = lambda t: t + 0.005
    times4 = lambda s: 4.0 * s
    turn = lambda q: rotate_about_z(q, math.radians(2))
    changed("q_ItoL", base_li, li, ["extrinsics", "lidar", "q_ItoL_wxyz"], turn)
    changed("p_IinL", base_li, li, ["extrinsics", "lidar", "p_IinL"], shift)
    changed("dt_LtoI", base_li, li, ["extrinsics", "lidar", "dt_LtoI"], later)
    changed("q_ItoC", base_ci, ci, ["extrinsics", "camera", "q_ItoC_wxyz"], turn)
    changed("p_IinC", base_ci, ci, ["extrinsics", "camera", "p_IinC"], shift)
    changed("dt_CtoI", base_ci, ci, ["extrinsics", "camera", "dt_CtoI"], later)
    for key in ("sigma_a", "sigma_g", "sigma_ba", "sigma_bg"):
        changed(key, base_li, li, ["noise", "imu", key], times4)
    changed("sigma_point", base_li, li, ["noise", "lidar", "sigma_point"], times4)
    changed("sigma_pixel", base_ci, ci, ["noise", "camera", "sigma_pixel"], times4)

    # licd --replay uses them too.
    d_base = r.licd_replay("licd_base", li)
    moved = copy.deepcopy(li)
    moved["extrinsics"]["lidar"]["p_IinL"] = shift(moved["extrinsics"]["lidar"]["p_IinL"])
    d_moved = r.licd_replay("licd_moved", moved)
    d = max_position_difference(d_base, d_moved)
    print(f"licd --replay, extrinsics.lidar.p_IinL + 5 cm: max position change {d:.3g} m")
    if not d_base or not d > 1e-6:
        failures.append("licd --replay: changing extrinsics.lidar.p_IinL left the trajectory unchanged")

    if failures:
        sys.exit("\n".join(failures))
    print("every extrinsic and noise value of licd.yaml changes the trajectory")


if __name__ == "__main__":
    main()
