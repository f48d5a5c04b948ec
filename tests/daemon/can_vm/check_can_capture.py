"""Checks a candump -L log of licd's CAN outputs (classic + CAN FD on one bus) with canmatrix.

Against config/licd.dbc: every DBC message is on the bus with its size and FD flag, nothing
else is; every frame's E2E CRC-8 (data id from E2E_DataID) is valid; alive counters advance by
one per frame, 0..14; the cycle time is the configured GenMsgCycleTime; the classic frames of a
cycle and the FD frame carry the same pose; and the decoded poses follow lic-sim's ground truth
(posyaw-aligned: the estimator's world differs from lic-sim's by yaw and position).
Usage: check_can_capture.py licd.dbc candump.log groundtruth.txt duration_s
"""
import bisect
import math
import os
import re
import statistics
import sys
import warnings

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from decode_can_dbc import crc8_sae_j1850  # noqa: E402 (exits 77 without canmatrix)

import canmatrix  # noqa: E402
import canmatrix.formats  # noqa: E402

warnings.simplefilter("ignore")
LINE = re.compile(r"^\((\d+\.\d+)\) (\S+) ([0-9A-F]+)(##|#)([0-9A-F]*)$")
TRACKING = 1
DEGRADED = 2
CAUSE_DEGENERATE = 11  # config/licd.dbc, Cause


def read_candump(path):
    """[(t_s, id, fd, bytes)] of a candump -L log; FD lines carry a flags nibble first."""
    frames = []
    with open(path) as f:
        for line in f:
            m = LINE.match(line.strip())
            if not m:
                raise SystemExit(f"FAIL: unparsable candump line {line!r}")
            fd = m[4] == "##"
            payload = m[5][1:] if fd else m[5]
            frames.append((float(m[1]), int(m[3], 16), fd, bytes.fromhex(payload)))
    return frames


def read_groundtruth(path):
    """TUM lines: t, [x, y, z], quaternion (w, x, y, z)."""
    rows = []
    with open(path) as f:
        for line in f:
            if line.strip() and not line.startswith("#"):
                v = [float(x) for x in line.split()]
                rows.append((v[0], v[1:4], (v[7], v[4], v[5], v[6])))
    return rows


def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def transpose(a):
    return [list(r) for r in zip(*a)]


def rot_z(yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]]


def rot_from_euler_zyx(roll, pitch, yaw):
    """R_ItoG = Rz(yaw) Ry(pitch) Rx(roll), as the DBC comment defines the angles."""
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    ry = [[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]]
    rx = [[1, 0, 0], [0, cr, -sr], [0, sr, cr]]
    return mat_mul(rot_z(yaw), mat_mul(ry, rx))


def rot_from_quat(q):
    w, x, y, z = q
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]


def angle_between(a, b):
    r = mat_mul(transpose(a), b)
    return math.degrees(math.acos(max(-1.0, min(1.0, (r[0][0] + r[1][1] + r[2][2] - 1) / 2))))


def gt_at(gt, times, t):
    """Ground truth at t: position interpolated, orientation normalized-lerped, velocity by
    central difference; None outside its span."""
    i = bisect.bisect_right(times, t)
    if i == 0 or i >= len(gt):
        return None
    (t0, p0, q0), (t1, p1, q1) = gt[i - 1], gt[i]
    a = (t - t0) / (t1 - t0)
    p = [p0[k] + a * (p1[k] - p0[k]) for k in range(3)]
    sign = 1.0 if sum(x * y for x, y in zip(q0, q1)) >= 0 else -1.0
    q = [q0[k] + a * (sign * q1[k] - q0[k]) for k in range(4)]
    n = math.sqrt(sum(x * x for x in q))
    j0, j1 = max(i - 3, 0), min(i + 2, len(gt) - 1)
    v = [(gt[j1][1][k] - gt[j0][1][k]) / (gt[j1][0] - gt[j0][0]) for k in range(3)]
    return p, rot_from_quat([x / n for x in q]), v


def posyaw_alignment(est, ref):
    """Yaw and translation taking est positions onto ref (least squares, closed form)."""
    n = len(est)
    me = [sum(p[k] for p in est) / n for k in range(3)]
    mr = [sum(p[k] for p in ref) / n for k in range(3)]
    s_cos = s_sin = 0.0
    for e, r in zip(est, ref):
        ex, ey, rx, ry = e[0] - me[0], e[1] - me[1], r[0] - mr[0], r[1] - mr[1]
        s_cos += ex * rx + ey * ry
        s_sin += ex * ry - ey * rx
    yaw = math.atan2(s_sin, s_cos)
    R = rot_z(yaw)
    t = [mr[k] - sum(R[k][j] * me[j] for j in range(3)) for k in range(3)]
    return R, t


class Checker:
    def __init__(self, db):
        self.db = db
        self.failures = []

    def expect(self, ok, what):
        if not ok:
            self.failures.append(what)
        return ok

    def frames_match_the_dbc(self, frames):
        """Ids, sizes, FD flags, CRCs and alive counters; returns {name: [(t, decoded)]}."""
        by_name, counters = {}, {}
        for t, can_id, fd, data in frames:
            frame = self.db.frame_by_id(canmatrix.ArbitrationId(can_id))
            if not self.expect(frame is not None, f"frame 0x{can_id:x} is not in the DBC"):
                continue
            self.expect(frame.size == len(data) and bool(frame.is_fd) == fd,
                        f"{frame.name}: {len(data)} bytes fd={fd}, DBC {frame.size} fd={frame.is_fd}")
            decoded = {k: v.phys_value for k, v in frame.decode(data).items()}
            data_id = int(frame.attributes.get("E2E_DataID", can_id))
            crc = crc8_sae_j1850(bytes([data_id & 0xFF, data_id >> 8]) + data[1:])
            self.expect(data[0] == crc, f"{frame.name} at {t}: CRC {data[0]:#x}, computed {crc:#x}")
            counter = int(decoded["AliveCounter"])
            if frame.name in counters:
                self.expect(counter == (counters[frame.name] + 1) % 15,
                            f"{frame.name} at {t}: alive counter {counter} after {counters[frame.name]}")
            counters[frame.name] = counter
            by_name.setdefault(frame.name, []).append((t, decoded))
        names = sorted(f.name for f in self.db.frames)
        self.expect(sorted(by_name) == names, f"messages on the bus {sorted(by_name)}, DBC {names}")
        return by_name

    def cycle_time_is_configured(self, by_name, real_time):
        """Never faster than configured; as configured when the guest kept real time (licd
        skips the cycles it missed instead of bursting, so a CPU-starved guest sends fewer)."""
        for frame in self.db.frames:
            stamps = [t for t, _ in by_name.get(frame.name, [])]
            if len(stamps) < 10:
                self.expect(False, f"{frame.name}: only {len(stamps)} frames")
                continue
            cycle_s = int(frame.attributes.get("GenMsgCycleTime", 20)) / 1000.0
            periods = [b - a for a, b in zip(stamps, stamps[1:])]
            mean, median = statistics.fmean(periods), statistics.median(periods)
            print(f"{frame.name}: {len(stamps)} frames, period mean {mean * 1e3:.2f} ms, "
                  f"median {median * 1e3:.2f} ms, max {max(periods) * 1e3:.1f} ms")
            self.expect(median > 0.9 * cycle_s, f"{frame.name}: median period {median:.4f} s, configured {cycle_s} s")
            if real_time:
                self.expect(abs(mean - cycle_s) < 0.25 * cycle_s and abs(median - cycle_s) < 0.1 * cycle_s,
                            f"{frame.name}: period mean {mean:.4f} s, median {median:.4f} s, configured {cycle_s} s")
        counts = {name: len(v) for name, v in by_name.items()}
        self.expect(max(counts.values()) - min(counts.values()) <= 1,
                    f"frames per message differ: {counts}")

    def classic_cycles(self, by_name):
        """The six classic messages of each cycle, merged into one dict (same pose)."""
        names = ["LICD_Status", "LICD_PositionXY", "LICD_PositionZ", "LICD_Orientation",
                 "LICD_Velocity", "LICD_Accuracy"]
        n = min(len(by_name.get(name, [])) for name in names)
        cycles = []
        for i in range(n):
            merged = {}
            for name in names:
                merged.update(by_name[name][i][1])
            cycles.append(merged)
        return cycles

    def classic_and_fd_agree(self, classic, fd):
        """Both outputs encode the same pose each cycle; matched by the pose sequence."""
        fd_by_seq = {int(d["PoseSeq"]) & 0xFFFF: d for _, d in fd}
        tol = {"PosX": 0.0056, "PosY": 0.0056, "PosZ": 0.0056, "Roll": 0.0101, "Pitch": 0.0101,
               "Yaw": 0.0101, "VelX": 0.0101, "VelY": 0.0101, "VelZ": 0.0101}
        matched = 0
        for c in classic:
            f = fd_by_seq.get(int(c["PoseSeq"]))
            if f is None:
                continue
            matched += 1
            for name, limit in tol.items():
                self.expect(abs(float(c[name]) - float(f[name])) <= limit,
                            f"pose {int(f['PoseSeq'])}: {name} classic {c[name]}, FD {f[name]}")
            self.expect(int(c["TimeMs"]) == int(f["TimeMs"]) % (1 << 24),
                        f"pose {int(f['PoseSeq'])}: TimeMs classic {c['TimeMs']}, FD {f['TimeMs']}")
            for name in ("State", "SensorImu", "SensorLidar", "SensorCamera", "ResetCounter"):
                self.expect(int(c[name]) == int(f[name]), f"pose {int(f['PoseSeq'])}: {name} differs")
        self.expect(matched >= 0.9 * len(classic), f"only {matched} of {len(classic)} classic cycles match an FD frame")

    def status_is_plausible(self, fd, duration_s):
        states = [int(d["State"]) for _, d in fd]
        first = states.index(TRACKING) if TRACKING in states else len(states)
        tracked = states[first:]
        self.expect(len(tracked) > 0.8 * (duration_s - 2.5) / 0.02,
                    f"{len(tracked)} cycles from the first tracking one on, for {duration_s} s")
        rows = [d for _, d in fd[first:]]
        # LiDAR-only start-up in the room: until planes of three normals are in the window the
        # health truthfully says degraded, cause degenerate (docs/health.md); anything else
        # after tracking began is a fault.
        degenerate = [int(d["State"]) == DEGRADED and int(d["Cause"]) == CAUSE_DEGENERATE for d in rows]
        print(f"degraded (degenerate) in {sum(degenerate)} of {len(rows)} cycles after tracking began")
        self.expect(sum(s == TRACKING or g for s, g in zip(tracked, degenerate)) >= 0.95 * len(tracked),
                    f"states after tracking began: {set(tracked)}")
        self.expect(tracked[-1] == TRACKING, f"final state {tracked[-1]}, not tracking")
        self.expect(all(int(d["SensorImu"]) == 1 and int(d["SensorCamera"]) == 0 for d in rows),
                    "sensor flags: IMU not always set or the (disabled) camera set")
        # The LiDAR bit marks a pose whose filter had a LiDAR update within the contribution
        # window (status.contribution_window_s, 1 s): from the first LiDAR update on, every
        # tracking cycle of this recording (LiDAR throughout) carries it.
        bits = [int(d["SensorLidar"]) for d in rows]
        lidar = sum(bits)
        print(f"LiDAR bit in {lidar} of {len(rows)} tracking cycles")
        first_lidar = bits.index(1) if 1 in bits else len(bits)
        self.expect(first_lidar < 0.2 * len(rows), f"first LiDAR bit at tracking cycle {first_lidar} of {len(rows)}")
        self.expect(all(bits[first_lidar:]), f"LiDAR bit dropped after the first update ({lidar} of {len(rows)} cycles)")
        self.expect(len({int(d["ResetCounter"]) for d in rows}) == 1, "re-initializations while tracking")
        seqs = [int(d["PoseSeq"]) for d in rows]
        # A cycle repeats the latest pose when none came since the last (a stall of the guest).
        self.expect(all(b >= a for a, b in zip(seqs, seqs[1:])), "pose sequence decreasing")
        # One pose per 200 Hz IMU sample, in the recording's time.
        span_s = (int(rows[-1]["TimeMs"]) - int(rows[0]["TimeMs"])) / 1000.0 if rows else 0.0
        rate = (seqs[-1] - seqs[0]) / span_s if span_s > 0 else 0.0
        self.expect(abs(rate - 200.0) < 10.0, f"pose sequence advances {rate:.1f} per second of pose time")
        # Known (not saturated at 65.535 m), below 1 m, not all zero (sub-mm ones round to 0).
        stds = [float(d[k]) for d in rows for k in ("PosStdX", "PosStdY", "PosStdZ")]
        self.expect(stds and 0 < max(stds) < 1.0, f"position std in [{min(stds, default=0)}, {max(stds, default=0)}] m")
        return rows

    def poses_follow_the_groundtruth(self, rows, gt):
        times = [g[0] for g in gt]
        est_p, ref_p, pairs = [], [], []
        for d in rows:
            ref = gt_at(gt, times, int(d["TimeMs"]) / 1000.0)
            if ref is None:
                continue
            p = [float(d["PosX"]), float(d["PosY"]), float(d["PosZ"])]
            R = rot_from_euler_zyx(*(math.radians(float(d[k])) for k in ("Roll", "Pitch", "Yaw")))
            v = [float(d["VelX"]), float(d["VelY"]), float(d["VelZ"])]
            est_p.append(p)
            ref_p.append(ref[0])
            pairs.append((p, R, v, ref))
        if not self.expect(len(pairs) > 0.9 * len(rows), f"{len(pairs)} of {len(rows)} poses inside the ground truth"):
            return
        Ra, ta = posyaw_alignment(est_p, ref_p)
        dp2 = dq2 = dv2 = 0.0
        for p, R, v, (gp, gR, gv) in pairs:
            pa = [sum(Ra[k][j] * p[j] for j in range(3)) + ta[k] for k in range(3)]
            va = [sum(Ra[k][j] * v[j] for j in range(3)) for k in range(3)]
            dp2 += sum((a - b) ** 2 for a, b in zip(pa, gp))
            dv2 += sum((a - b) ** 2 for a, b in zip(va, gv))
            dq2 += angle_between(mat_mul(Ra, R), gR) ** 2
        n = len(pairs)
        rmse_p, rmse_q, rmse_v = math.sqrt(dp2 / n), math.sqrt(dq2 / n), math.sqrt(dv2 / n)
        length = sum(math.dist(a, b) for a, b in zip(ref_p, ref_p[1:]))
        print(f"CAN poses vs ground truth over {n} cycles, {length:.1f} m: position RMSE {rmse_p:.4f} m, "
              f"orientation {rmse_q:.3f} deg, velocity {rmse_v:.4f} m/s")
        self.expect(length > 2.0, f"trajectory only {length:.2f} m long")
        # test_licd_hil measures ~0.009 m and 0.11 deg over 20 s; the bounds are ~5x that.
        self.expect(rmse_p < 0.05, f"position RMSE {rmse_p:.4f} m")
        self.expect(rmse_q < 0.5, f"orientation RMSE {rmse_q:.3f} deg")
        self.expect(rmse_v < 0.1, f"velocity RMSE {rmse_v:.4f} m/s")


def main():
    dbc, log, groundtruth, duration_s = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
    checker = Checker(canmatrix.formats.loadp_flat(dbc))
    frames = read_candump(log)
    print(f"candump: {len(frames)} frames")
    by_name = checker.frames_match_the_dbc(frames)
    if by_name.get("LICD_PoseFD"):
        # Did the poses keep up with the wall clock (pose time vs bus time)?
        fd = by_name["LICD_PoseFD"]
        pace = (int(fd[-1][1]["TimeMs"]) - int(fd[0][1]["TimeMs"])) / 1000.0 / max(fd[-1][0] - fd[0][0], 1e-9)
        real_time = pace > 0.95
        print(f"pose time advanced {pace:.2f} s per s on the bus")
        if not real_time:
            print("NOTE: the guest fell behind real time (CPU-starved machine): the cycle time is "
                  "checked only for not being shorter than configured")
        checker.cycle_time_is_configured(by_name, real_time)
        classic = checker.classic_cycles(by_name)
        checker.classic_and_fd_agree(classic, by_name["LICD_PoseFD"])
        rows = checker.status_is_plausible(by_name["LICD_PoseFD"], duration_s)
        checker.poses_follow_the_groundtruth(rows, read_groundtruth(groundtruth))
    for f in checker.failures[:30]:
        print("FAIL:", f)
    if checker.failures:
        print(f"{len(checker.failures)} failures")
        sys.exit(1)
    print("PASS: every DBC message, CRCs, alive counters, cycle time and poses as expected")


if __name__ == "__main__":
    main()
