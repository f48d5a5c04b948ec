#include "licd/eval/evaluate.hpp"

#include <filesystem>

#include "licd/tools/groundtruth_io.hpp"
#include "licd/tools/trajectory_io.hpp"

namespace licd::eval {

namespace {

constexpr std::size_t kMinimumPairs = 3;  // se3 alignment and any meaningful RMSE

// Fails on malformed lines unless tolerated: a half-written file must not pass silently.
void check_rejections(const std::string& what, const std::filesystem::path& path,
                      std::size_t rejected, const std::string& first_error, bool tolerate) {
  if (rejected > 0 && !tolerate) {
    throw EvalError(what + " " + path.string() + ": " + std::to_string(rejected) +
                    " malformed line(s), first at " + first_error +
                    " (use --tolerate-malformed to skip them)");
  }
}

std::vector<StampedPose> read_trajectory(const std::string& what, const std::filesystem::path& path,
                                         bool tolerate, std::size_t* rejected,
                                         std::size_t* non_increasing) {
  licd::tools::TrajectoryReadResult read;
  try {
    read = licd::tools::read_trajectory_file(path);  // TUM or EuRoC CSV
  } catch (const std::exception& e) {
    throw EvalError(e.what());
  }
  check_rejections(what, path, read.lines_rejected, read.first_error, tolerate);
  *rejected = read.lines_rejected;
  *non_increasing = drop_non_increasing(read.poses);
  if (read.poses.empty()) {
    throw EvalError(what + " " + path.string() + " contains no valid pose");
  }
  return std::move(read.poses);
}

Association associate_checked(const std::vector<StampedPose>& gt,
                              const std::vector<StampedPose>& est, const EvalOptions& options) {
  Association pairs = associate(gt, est, options.max_gt_gap_s);
  if (pairs.est.size() < kMinimumPairs) {
    throw EvalError("only " + std::to_string(pairs.est.size()) + " estimate(s) overlap the ground truth (" +
                    std::to_string(pairs.rejected_outside) + " outside its time span [" +
                    std::to_string(gt.front().t) + ", " + std::to_string(gt.back().t) + "] s, " +
                    std::to_string(pairs.rejected_gap) + " in its gaps); need at least " +
                    std::to_string(kMinimumPairs));
  }
  return pairs;
}

void evaluate_nees(const RunInputs& inputs, const EvalOptions& options, const Association& pairs,
                   RunResult& run) {
  CovarianceReadResult read;
  try {
    read = read_covariance(*inputs.covariance);
  } catch (const std::exception& e) {
    throw EvalError(e.what());
  }
  check_rejections("covariance", *inputs.covariance, read.lines_rejected, read.first_error,
                   options.tolerate_malformed);
  run.counts.cov_lines = read.covariances.size();
  run.counts.cov_rejected = read.lines_rejected;
  run.nees_alignment = align(options.nees_align, pairs);
  run.nees = nees(pairs, read.covariances, run.nees_alignment);
  if (run.nees->t.empty()) {
    throw EvalError("covariance " + inputs.covariance->string() +
                    ": no line matches an associated estimate stamp (" +
                    std::to_string(run.nees->unmatched) + " unmatched, " +
                    std::to_string(run.nees->singular) + " singular)");
  }
}

void evaluate_calibration(const RunInputs& inputs, const EvalOptions& options, RunResult& run) {
  if (!inputs.true_calibration) {
    throw EvalError("--calibration needs --true-calibration (the simulator's calibration.yaml)");
  }
  CalibrationSet truth;
  CalibrationReadResult read;
  try {
    truth = read_true_calibration(*inputs.true_calibration);
    read = read_calibration(*inputs.calibration);
  } catch (const std::exception& e) {
    throw EvalError(e.what());
  }
  check_rejections("calibration estimate", *inputs.calibration, read.lines_rejected,
                   read.first_error, options.tolerate_malformed);
  run.counts.calib_lines = read.samples.size();
  run.counts.calib_rejected = read.lines_rejected;
  run.calibration = calibration_errors(read.samples, truth, &run.counts.calib_unknown_sensor);
  if (run.calibration.empty()) {
    throw EvalError("calibration estimate " + inputs.calibration->string() +
                    ": no sample of a sensor listed in " + inputs.true_calibration->string());
  }
}

}  // namespace

RunResult evaluate_run(const RunInputs& inputs, const EvalOptions& options) {
  RunResult run;
  run.name = inputs.name;
  auto& c = run.counts;
  const auto gt = read_trajectory("ground truth", inputs.groundtruth, options.tolerate_malformed,
                                  &c.gt_rejected, &c.gt_non_increasing);
  const auto est = read_trajectory("estimate", inputs.estimate, options.tolerate_malformed,
                                   &c.est_rejected, &c.est_non_increasing);
  c.gt_poses = gt.size();
  c.est_poses = est.size();
  const Association pairs = associate_checked(gt, est, options);
  c.associated = pairs.est.size();
  c.outside_gt = pairs.rejected_outside;
  c.gt_gap = pairs.rejected_gap;

  try {
    run.ate_alignment = align(options.ate_align, pairs);
  } catch (const std::invalid_argument& e) {
    throw EvalError(e.what());
  }
  run.gt = pairs.gt;
  run.est_aligned = apply_alignment(run.ate_alignment, pairs.est);
  run.errors = pose_errors(run.est_aligned, run.gt);
  run.ate = ate(run.errors);
  run.trajectory_length_m = cumulative_distance(run.gt).back();
  const auto lengths = options.rpe_lengths_m.empty()
                           ? default_segment_lengths(run.trajectory_length_m)
                           : options.rpe_lengths_m;
  run.rpe = rpe(run.est_aligned, run.gt, lengths);  // rigid alignments leave RPE unchanged; sim3 scales

  if (inputs.covariance) evaluate_nees(inputs, options, pairs, run);
  if (inputs.calibration) evaluate_calibration(inputs, options, run);
  return run;
}

RunInputs run_inputs_from_directory(const std::filesystem::path& dir,
                                    const std::optional<std::filesystem::path>& groundtruth,
                                    const std::optional<std::filesystem::path>& true_calibration) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw EvalError("run directory " + dir.string() + " does not exist");
  RunInputs inputs;
  inputs.name = dir.filename().empty() ? dir.parent_path().filename().string() : dir.filename().string();
  inputs.estimate = dir / "EST.txt";
  if (!fs::exists(inputs.estimate)) throw EvalError("run directory " + dir.string() + " has no EST.txt");
  if (fs::exists(dir / "groundtruth.txt")) {
    inputs.groundtruth = dir / "groundtruth.txt";
  } else if (groundtruth) {
    inputs.groundtruth = *groundtruth;
  } else {
    throw EvalError("run directory " + dir.string() + " has no groundtruth.txt and no --groundtruth given");
  }
  if (fs::exists(dir / "COV.txt")) inputs.covariance = dir / "COV.txt";
  if (fs::exists(dir / "CALIB.txt")) inputs.calibration = dir / "CALIB.txt";
  if (fs::exists(dir / "calibration.yaml")) {
    inputs.true_calibration = dir / "calibration.yaml";
  } else {
    inputs.true_calibration = true_calibration;
  }
  if (inputs.calibration && !inputs.true_calibration) inputs.calibration.reset();  // nothing to compare with
  return inputs;
}

Aggregate aggregate(const std::vector<RunResult>& runs) {
  Aggregate total;
  total.runs = runs.size();
  for (const auto& run : runs) {
    total.ate_position_m += run.ate.position_rmse_m;
    total.ate_orientation_deg += run.ate.orientation_rmse_deg;
    if (run.nees) {
      ++total.nees_runs;
      total.nees_orientation += run.nees->mean_orientation;
      total.nees_position += run.nees->mean_position;
    }
  }
  if (total.runs > 0) {
    total.ate_position_m /= static_cast<double>(total.runs);
    total.ate_orientation_deg /= static_cast<double>(total.runs);
  }
  if (total.nees_runs > 0) {
    total.nees_orientation /= static_cast<double>(total.nees_runs);
    total.nees_position /= static_cast<double>(total.nees_runs);
  }
  return total;
}

}  // namespace licd::eval
