#!/usr/bin/python3
"""lic-montecarlo: the paper's Monte-Carlo table (Sec. VI, "Averaged ATE and NEES over 12
simulation runs with and without online calibration"), reproduced with licd's own tools.

For every seed, lic-sim simulates the room world along the EuRoC V1_01 motion once, with the
paper's parameters (IMU 200 Hz, camera 10 Hz, LiDAR 7 Hz = 420 rpm) and --perturb-calib (which
only changes estimator.yaml). Six estimator configurations are derived from that one recording:

  true w/ calib      true calibration, online calibration on,  IMU + camera + LiDAR
  bad w/ calib       perturbed calibration, online calibration on
  bad w/o calib      perturbed calibration, online calibration off
  true w/o calib     true calibration, online calibration off
  IC true w/o calib  IMU + camera only, true calibration, off
  LI true w/ calib   IMU + LiDAR only, true calibration, on
  (LI bad w/ calib   IMU + LiDAR only, perturbed, on: --configs LI_bad_w_calib, with --yaw-only
                     the paper's degenerate-motion experiment)

Simulations and replays share one pool of --jobs slots (longest job first, no phase barrier:
a seed's replays are ready as soon as its recording is), and lic-sim writes only the streams the
selected configurations use, with uncompressed images (PGM: the same pixels, far cheaper to
decode in every replay than noisy PNGs). OUT/run.json records every job's wall and CPU time.

Every (seed, configuration) is replayed by lic-replay (--jobs in parallel), evaluated by lic-eval
(ATE posyaw, NEES first-pose aligned, docs/evaluation.md), and the MSCKF / SLAM planes per scan
come from lic-replay's STATS.csv. The table goes to stdout, OUT/table.md and, with --results,
to a Markdown report beside the paper's numbers (docs/results.md).
"""
import argparse
import copy
import csv
import datetime
import heapq
import json
import math
import os
import pathlib
import shlex
import subprocess
import sys
import threading
import time

import yaml

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tools/eval"))
import runtime_report  # noqa: E402  (tools/eval/runtime_report.py)

# name, calibration source, online calibration, sensors
CONFIGS = [
    ("true w/ calib", "true", True, "imu,camera,lidar"),
    ("bad w/ calib", "bad", True, "imu,camera,lidar"),
    ("bad w/o calib", "bad", False, "imu,camera,lidar"),
    ("true w/o calib", "true", False, "imu,camera,lidar"),
    ("IC true w/o calib", "true", False, "imu,camera"),
    ("LI true w/ calib", "true", True, "imu,lidar"),
]
TABLE_CONFIGS = [c[0] for c in CONFIGS]
# Not in the table: the degenerate-motion experiment (--yaw-only --configs LI_bad_w_calib).
CONFIGS.append(("LI bad w/ calib", "bad", True, "imu,lidar"))

# The paper's Table (ATE deg, ATE m, Ori. NEES, Pos. NEES); it gives no LI row and the plane
# counts only for the full system: 14.61 MSCKF and 1.60 SLAM planes per scan.
PAPER = {
    "true w/ calib": (0.118, 0.020, 2.210, 0.185),
    "bad w/ calib": (0.129, 0.021, 2.216, 0.221),
    "bad w/o calib": (0.148, 0.024, 2.677, 0.246),
    "true w/o calib": (0.122, 0.021, 2.233, 0.208),
    "IC true w/o calib": (0.159, 0.027, 2.237, 0.314),
}
PAPER_PLANES = (14.61, 1.60)

# calibration_true.yaml carries the estimator-form keys too (tools/sim/src/outputs.cpp).
CALIB_KEYS = {"camera": ("cam0", ("R_CtoI", "p_IinC", "dt_CtoI")),
              "lidar": ("lidar0", ("R_LtoI", "p_IinL", "dt_LtoI"))}


def slug(name):
    return name.replace(" ", "_").replace("/", "")


def log(msg):
    print(f"lic-montecarlo: {msg}", file=sys.stderr, flush=True)


def run(cmd, log_file):
    """Runs cmd, its output to log_file; returns its CPU time (user + system, s)."""
    with open(log_file, "w") as f:
        p = subprocess.Popen(cmd, stdout=f, stderr=subprocess.STDOUT)
        _, status, usage = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))} exited with {p.returncode} (log: {log_file})")
    return usage.ru_utime + usage.ru_stime


def streams(configs):
    """The sensors any selected configuration replays: lic-sim renders nothing else (the
    streams have their own random generators, so the others' bytes do not change)."""
    return {s for c in configs for s in c[3].split(",")}


def simulate(args, seed, sim_dir, sensors):
    # A recording is reused only if it has every stream the rows need (an LI-only one has no cam0).
    needed = ["estimator.yaml", "recording.yaml"] + (["cam0"] if "camera" in sensors else []) \
        + (["lidar.pcap"] if "lidar" in sensors else [])
    if args.reuse and all((sim_dir / f).exists() for f in needed):
        return 0.0
    sim_dir.mkdir(parents=True, exist_ok=True)
    cmd = ["nice", "-n", str(args.nice), str(args.sim_exe), "--out", str(sim_dir),
           "--trajectory", str(args.trajectory), "--world", "room", "--seed", str(seed),
           "--imu-rate", "200", "--camera-rate", "10", "--lidar-rpm", "420", "--perturb-calib"]
    if args.duration:
        cmd += ["--duration", str(args.duration)]
    if args.yaw_only:
        cmd += ["--yaw-only"]
    cmd += shlex.split(args.sim_args)
    cmd += ["--image-format", "pgm"] if "camera" in sensors else ["--no-camera"]
    cmd += [] if "lidar" in sensors else ["--no-lidar"]
    return run(cmd, sim_dir.parent / f"{sim_dir.name}.sim.log")


def merge_sections(config, spec):
    """--merge-sections FILE:imu,init: those sections of FILE (e.g. config/datasets/euroc.yaml,
    for the real IMU) replace the recording's key by key."""
    if not spec:
        return
    file, _, sections = spec.rpartition(":")
    source = yaml.safe_load(pathlib.Path(file).read_text())
    for section in sections.split(","):
        config.setdefault(section, {}).update(source[section])


def derive_config(sim_dir, source, online, out_file, merge=""):
    """estimator.yaml of the recording with the true or the perturbed calibration, online
    calibration on or off (the only two knobs the table varies)."""
    config = yaml.safe_load((sim_dir / "estimator.yaml").read_text())
    merge_sections(config, merge)
    truth = yaml.safe_load((sim_dir / "calibration_true.yaml").read_text())
    for section, (sensor, keys) in CALIB_KEYS.items():
        calib = config[section]["calibration"]
        if source == "true":
            for k in keys:
                calib[k] = copy.deepcopy(truth[sensor][k])
        calib["estimate_extrinsics"] = online
        calib["estimate_time_offset"] = online
    out_file.write_text(yaml.safe_dump(config, sort_keys=False))


def link(target, name):
    if name.is_symlink() or name.exists():
        name.unlink()
    name.symlink_to(os.path.relpath(target, name.parent))


def replay(args, sim_dir, run_dir, config_row):
    name, source, online, sensors = config_row
    run_dir.mkdir(parents=True, exist_ok=True)
    derive_config(sim_dir, source, online, run_dir / "estimator.yaml", args.merge_sections)
    link(sim_dir / "groundtruth.txt", run_dir / "groundtruth.txt")
    link(sim_dir / "calibration_true.yaml", run_dir / "calibration.yaml")
    cmd = ["nice", "-n", str(args.nice), str(args.replay_exe),
           "--config", str(run_dir / "estimator.yaml"), "--recording", str(sim_dir),
           "--sensors", sensors, "--trajectory-out", str(run_dir / "EST.txt"),
           "--covariance-out", str(run_dir / "COV.txt"), "--calibration-out", str(run_dir / "CALIB.txt"),
           "--stats-out", str(run_dir / "STATS.csv")]
    return run(cmd, run_dir / "replay.log")


def planes_per_scan(run_dirs):
    msckf, slam, scans = 0, 0, 0
    for d in run_dirs:
        with open(d / "STATS.csv") as f:
            for row in csv.DictReader(f):
                if row["sensor"].startswith("lidar"):
                    scans += 1
                    msckf += int(row["msckf_planes"])
                    slam += int(row["slam_planes"])
    if scans == 0:
        return math.nan, math.nan
    return msckf / scans, slam / scans


def evaluate(args, name, run_dirs, out_dir):
    json_file = out_dir / f"{slug(name)}.json"
    cmd = [str(args.eval_exe), "--runs", *map(str, run_dirs), "--json", str(json_file)]
    if args.plots:
        cmd += ["--plots", str(out_dir / "plots" / slug(name))]
    run(cmd, out_dir / f"{slug(name)}.eval.log")
    mean = json.loads(json_file.read_text())["mean"]
    msckf, slam = planes_per_scan(run_dirs)
    return {"name": name, "runs": mean["runs"], "ate_deg": mean["ate_orientation_deg"],
            "ate_m": mean["ate_position_m"], "nees_ori": mean.get("nees_orientation", math.nan),
            "nees_pos": mean.get("nees_position", math.nan), "msckf_planes": msckf, "slam_planes": slam}


def fmt(x, digits):
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"


def table(rows):
    lines = ["| configuration | runs | ATE (deg) | ATE (m) | Ori. NEES | Pos. NEES | MSCKF planes / scan | SLAM planes / scan |",
             "|---|--:|--:|--:|--:|--:|--:|--:|"]
    for r in rows:
        lines.append(f"| {r['name']} | {r['runs']} | {fmt(r['ate_deg'], 3)} | {fmt(r['ate_m'], 3)} | "
                     f"{fmt(r['nees_ori'], 3)} | {fmt(r['nees_pos'], 3)} | {fmt(r['msckf_planes'], 2)} | "
                     f"{fmt(r['slam_planes'], 2)} |")
    return "\n".join(lines)


def paper_table():
    lines = ["| configuration | ATE (deg) | ATE (m) | Ori. NEES | Pos. NEES |", "|---|--:|--:|--:|--:|"]
    for name, v in PAPER.items():
        lines.append(f"| {name} | " + " | ".join(f"{x:.3f}" for x in v) + " |")
    return "\n".join(lines) + (f"\n\nPlanes per scan (full system): {PAPER_PLANES[0]} MSCKF, "
                               f"{PAPER_PLANES[1]} SLAM.")


def git_commit():
    try:
        head = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(REPO), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True).stdout.strip()
        return head + (" (with uncommitted changes)" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def runtime_section(args, seeds):
    """Per-stage CPU times of the full system (true w/ calib) over all seeds, if it ran."""
    stats = [args.out / slug(CONFIGS[0][0]) / f"seed{s:02d}/STATS.csv" for s in seeds]
    stats = [p for p in stats if p.exists()]
    if not stats:
        return ""
    data = runtime_report.read_stats(stats)
    return (f"\n## Runtime (true w/ calib, {len(stats)} runs, thread CPU per update)\n\n"
            + runtime_report.markdown(runtime_report.summary(data), data) + "\n")


def utc_now():
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def write_results(args, rows, path, seeds):
    # The commit, date and wall time of the replays (OUT/run.json), also with --report-only.
    run_info = json.loads((args.out / "run.json").read_text())
    commit, date, wall_s = run_info["commit"], run_info["date"], run_info["wall_s"]
    duration = f"{args.duration} s of" if args.duration else "the whole"
    text = f"""# Results: Monte-Carlo table (paper Sec. VI)

Produced by `tools/montecarlo/lic_montecarlo.py` (docs/evaluation.md, *Monte-Carlo runner*);
do not edit by hand, rerun it.

- commit: `{commit}`, date: {date} (simulation and replays){'; report written ' + utc_now() if args.report_only else ''}
- {args.seeds} seeds (first seed {args.first_seed}), {duration} EuRoC V1_01 motion{' (yaw only)' if args.yaw_only else ''},
  room world; IMU 200 Hz, camera 10 Hz, LiDAR 7 Hz (420 rpm); "bad" = lic-sim --perturb-calib
  (0.001 rad, 0.01 m, 0.01 s per axis, camera and LiDAR)
- ATE: posyaw alignment over the whole run; NEES: first-pose alignment, time average, then the
  mean over the runs (lic-eval)
- wall time of the simulations and replays {wall_s / 60:.1f} min with {run_info["jobs"]} parallel jobs

## licd

{table(rows)}

## The paper (Zuo et al., IROS 2020, Table "Averaged ATE and NEES over 12 simulation runs")

{paper_table()}
{runtime_section(args, seeds)}"""
    path.write_text(text + kept_sections(path))


KEEP_MARKER = "<!-- kept by lic_montecarlo.py: sections below are other runs, not rewritten -->"


def kept_sections(path):
    """What follows KEEP_MARKER in the existing file (e.g. the real-IMU runs in docs/results.md,
    made with --sim-args): a rerun of the pure-simulation table keeps it."""
    if not path.exists():
        return ""
    old = path.read_text()
    at = old.find(KEEP_MARKER)
    return "" if at < 0 else "\n" + old[at:]


# CPU cost of a job, s per 100 s of V1_01 (measured on the whole V1_01, 2 seeds, docs/evaluation.md):
# the pool starts the costliest ready job first, so the run ends on short jobs, not with one
# core waiting for a long one on the other.
SIM_COST = {True: 33.0, False: 9.0}  # with / without the camera
REPLAY_COST = {"true w/ calib": 16.0, "bad w/ calib": 16.0, "bad w/o calib": 14.5, "true w/o calib": 14.5,
               "IC true w/o calib": 7.0, "LI true w/ calib": 7.0, "LI bad w/ calib": 7.0}


class Pool:
    """Runs jobs on `slots` threads, the costliest ready job first. A job is (cost, label, fn);
    fn returns its CPU time and the jobs it makes ready (a recording: its replays). There is no
    phase barrier: a core never waits while any job is ready."""

    def __init__(self, slots):
        self.slots, self.ready, self.running, self.order = slots, [], 0, 0
        self.done, self.error = [], None
        self.cond = threading.Condition()

    def add(self, cost, label, fn):
        with self.cond:
            heapq.heappush(self.ready, (-cost, self.order, label, fn))
            self.order += 1
            self.cond.notify_all()

    def _next(self):
        with self.cond:
            while not self.ready and self.running and self.error is None:
                self.cond.wait()
            if self.error is not None or not self.ready:
                return None
            self.running += 1
            return heapq.heappop(self.ready)[2:]

    def _work(self):
        while (job := self._next()) is not None:
            label, fn = job
            t0 = time.monotonic()
            try:
                cpu_s, follow = fn()
            except Exception as e:  # noqa: BLE001  (re-raised by run())
                with self.cond:
                    self.error, self.running = e, self.running - 1
                    self.cond.notify_all()
                return
            wall_s = time.monotonic() - t0
            log(f"{label}: {wall_s:.0f} s wall, {cpu_s:.0f} s CPU")
            with self.cond:
                self.done.append({"job": label, "wall_s": round(wall_s, 1), "cpu_s": round(cpu_s, 1)})
            for f in follow:
                self.add(*f)
            with self.cond:
                self.running -= 1
                self.cond.notify_all()

    def run(self):
        threads = [threading.Thread(target=self._work) for _ in range(self.slots)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        if self.error is not None:
            raise self.error
        return self.done


def cpu_summary(done):
    """CPU seconds per job kind: 'sim' and each row's replays."""
    total = {}
    for d in done:
        kind = d["job"].split(" seed ")[0]
        total[kind] = round(total.get(kind, 0.0) + d["cpu_s"], 1)
    return total


def simulate_and_replay(args, seeds, sim_dirs, configs):
    t0 = time.monotonic()
    commit, date = git_commit(), utc_now()
    sensors = streams(configs)
    scale = (args.duration or 150.0) / 100.0

    def replay_job(s, c):
        run_dir = args.out / slug(c[0]) / f"seed{s:02d}"
        return (REPLAY_COST[c[0]] * scale, f"{c[0]} seed {s}: replay",
                lambda: (replay(args, sim_dirs[s], run_dir, c), []))

    def sim_job(s):
        def fn():
            return simulate(args, s, sim_dirs[s], sensors), [replay_job(s, c) for c in configs]
        return (SIM_COST["camera" in sensors] * scale, f"sim seed {s}: simulation", fn)

    pool = Pool(args.jobs)
    for s in seeds:
        pool.add(*sim_job(s))
    done = pool.run()
    wall_s = time.monotonic() - t0
    cpu = cpu_summary(done)
    log(f"{len(done)} jobs in {wall_s:.0f} s wall, {sum(cpu.values()):.0f} s CPU: "
        + ", ".join(f"{k} {v:.0f} s" for k, v in cpu.items()))
    info = {"commit": commit, "date": date, "wall_s": wall_s, "jobs": args.jobs, "cpu_s": cpu, "job_times": done}
    (args.out / "run.json").write_text(json.dumps(info, indent=1) + "\n")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--bin", type=pathlib.Path, default=REPO / "build", help="build directory (default: build/)")
    for tool, sub_path in (("sim", "tools/sim/lic-sim"), ("replay", "tools/replay/lic-replay"),
                           ("eval", "tools/eval/lic-eval")):
        p.add_argument(f"--{tool}-exe", type=pathlib.Path, help=f"default: BIN/{sub_path}")
    p.add_argument("--out", type=pathlib.Path, default=pathlib.Path("montecarlo"), help="output directory")
    p.add_argument("--seeds", type=int, default=12)
    p.add_argument("--first-seed", type=int, default=1)
    p.add_argument("--duration", type=float, default=None, help="s of the motion (default: whole V1_01)")
    p.add_argument("--trajectory", type=pathlib.Path,
                   default=pathlib.Path(os.environ.get("LICD_SHARED_DATA_DIR", REPO.parent / "shared/data"))
                   / "trajectories/euroc_V1_01_easy.txt")
    p.add_argument("--configs", default=",".join(slug(c) for c in TABLE_CONFIGS),
                   help="comma-separated subset of: " + ", ".join(slug(c[0]) for c in CONFIGS))
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--nice", type=int, default=10)
    p.add_argument("--yaw-only", action="store_true", help="lic-sim --yaw-only (degenerate motion)")
    p.add_argument("--merge-sections", default="", help="FILE:SECTION,...: those estimator sections "
                   "from FILE replace the recording's (e.g. config/datasets/euroc.yaml:imu,init)")
    p.add_argument("--sim-args", default="", help="more lic-sim arguments, e.g. the real IMU: "
                   "'--imu-csv mav0/imu0/data.csv --imu-noise mav0/imu0/sensor.yaml' (with --trajectory "
                   "the same sequence's ground truth)")
    p.add_argument("--reuse", action="store_true", help="keep recordings already in OUT/sim")
    p.add_argument("--report-only", action="store_true",
                   help="evaluate the replays already in OUT (no simulation, no replay)")
    p.add_argument("--plots", action="store_true", help="lic-eval plots per configuration in OUT/plots")
    p.add_argument("--results", type=pathlib.Path, help="write the Markdown report here (e.g. docs/results.md)")
    args = p.parse_args()
    args.sim_exe = args.sim_exe or args.bin / "tools/sim/lic-sim"
    args.replay_exe = args.replay_exe or args.bin / "tools/replay/lic-replay"
    args.eval_exe = args.eval_exe or args.bin / "tools/eval/lic-eval"
    wanted = args.configs.split(",")
    configs = [c for c in CONFIGS if slug(c[0]) in wanted]
    if len(configs) != len(wanted) or args.seeds < 1 or args.jobs < 1:
        p.error("unknown configuration in --configs, or --seeds/--jobs < 1")
    if not args.trajectory.exists():
        p.error(f"trajectory {args.trajectory} not found (set LICD_SHARED_DATA_DIR or --trajectory)")
    args.out.mkdir(parents=True, exist_ok=True)
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    sim_dirs = {s: args.out / "sim" / f"seed{s:02d}" for s in seeds}
    t0 = time.monotonic()
    if not args.report_only:
        simulate_and_replay(args, seeds, sim_dirs, configs)
    rows = [evaluate(args, c[0], [args.out / slug(c[0]) / f"seed{s:02d}" for s in seeds], args.out) for c in configs]
    print(table(rows))
    (args.out / "table.md").write_text(table(rows) + "\n")
    (args.out / "table.json").write_text(json.dumps(rows, indent=1))
    log(f"wall time {time.monotonic() - t0:.0f} s")
    if args.results:
        write_results(args, rows, args.results, seeds)
        log(f"wrote {args.results}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except (RuntimeError, runtime_report.StatsError) as e:
        log(f"error: {e}")
        sys.exit(1)
