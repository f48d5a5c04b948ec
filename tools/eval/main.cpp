// lic-eval: accuracy (ATE, RPE), consistency (NEES) and calibration errors of licd runs
// against ground truth. Formats and definitions: docs/evaluation.md.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "licd/eval/evaluate.hpp"
#include "licd/eval/report.hpp"
#include "licd/version.hpp"

namespace {

namespace fs = std::filesystem;
using namespace licd::eval;

struct Arguments {
  std::string groundtruth, true_calibration;
  std::vector<std::string> estimates, covariances, calibrations;  // parallel lists
  std::vector<std::string> runs;
  std::string align = "posyaw";
  std::string nees_align = "first";
  std::vector<double> rpe_lengths;
  double max_gt_gap = 0.5;
  bool tolerate_malformed = false;
  std::string plots, json, name = "run";
  std::string python = LICD_EVAL_PYTHON;
  std::string plot_script;
};

std::optional<fs::path> optional_path(const std::string& s) {
  if (s.empty()) return std::nullopt;
  return fs::path(s);
}

// plot_eval.py: --plot-script, $LICD_EVAL_PLOT_SCRIPT, beside the executable, installed copy.
fs::path find_plot_script(const std::string& given) {
  if (!given.empty()) return given;
  if (const char* env = std::getenv("LICD_EVAL_PLOT_SCRIPT")) return env;
  std::error_code ec;
  const fs::path beside = fs::read_symlink("/proc/self/exe", ec).parent_path() / "plot_eval.py";
  if (!ec && fs::exists(beside)) return beside;
  return LICD_EVAL_INSTALLED_PLOT_SCRIPT;
}

// Label of the k-th of several estimate files: its directory's name when those differ
// (runs/seed01/EST.txt -> seed01), else its file name without extension plus k.
std::string run_label(const std::vector<std::string>& estimates, std::size_t k) {
  if (estimates.size() == 1) return {};
  std::vector<std::string> parents;
  for (const auto& e : estimates) parents.push_back(fs::absolute(e).parent_path().filename().string());
  const bool unique_parents = std::set<std::string>(parents.begin(), parents.end()).size() == parents.size();
  if (unique_parents) return parents[k];
  return fs::path(estimates[k]).stem().string() + "_" + std::to_string(k + 1);
}

std::vector<RunInputs> runs_from_file_lists(const Arguments& a) {
  std::vector<RunInputs> runs;
  for (std::size_t k = 0; k < a.estimates.size(); ++k) {
    RunInputs in;
    in.name = a.estimates.size() == 1 ? a.name : run_label(a.estimates, k);
    in.groundtruth = a.groundtruth;
    in.estimate = a.estimates[k];
    if (!a.covariances.empty()) in.covariance = a.covariances[k];
    if (!a.calibrations.empty()) in.calibration = a.calibrations[k];
    in.true_calibration = optional_path(a.true_calibration);
    runs.push_back(in);
  }
  return runs;
}

std::vector<RunInputs> collect_runs(const Arguments& a) {
  if (a.runs.empty()) return runs_from_file_lists(a);
  std::vector<RunInputs> runs;
  for (const auto& dir : a.runs) {
    runs.push_back(run_inputs_from_directory(dir, optional_path(a.groundtruth),
                                             optional_path(a.true_calibration)));
  }
  return runs;
}

// Run labels name the plot directories: make repeated ones unique (seed, seed_2, ...).
void make_names_unique(std::vector<RunInputs>& runs) {
  std::set<std::string> seen;
  for (auto& run : runs) {
    std::string name = run.name;
    for (int k = 2; seen.count(name) > 0; ++k) name = run.name + "_" + std::to_string(k);
    run.name = name;
    seen.insert(name);
  }
}

void write_json_file(const std::string& path, const std::vector<RunResult>& results,
                     const Aggregate& total, const EvalOptions& options) {
  std::ofstream out(path);
  if (!out) throw EvalError("cannot write JSON file " + path);
  write_json(out, results, total, options);
}

// Writes the CSVs of every run and calls plot_eval.py once. Returns false if plotting failed.
bool make_plots(const Arguments& a, const std::vector<RunResult>& results, const EvalOptions& options) {
  const fs::path root = a.plots;
  std::vector<std::string> script_args = {find_plot_script(a.plot_script).string()};
  if (results.size() > 1) script_args.insert(script_args.end(), {"--summary", root.string()});
  for (const auto& run : results) {
    const fs::path dir = results.size() > 1 ? root / run.name : root;
    write_plot_data(dir, run, options);
    script_args.push_back(dir.string());
  }
  std::cout.flush();  // the script's output follows the report, not the other way round
  const int status = run_plot_script(a.python, script_args);
  if (status != 0) {
    std::cerr << "lic-eval: plotting failed (" << a.python << " " << script_args.front()
              << " exited with " << status << "); the CSV data is in " << root << "\n";
    return false;
  }
  std::cout << "plots written to " << root.string() << "\n";
  return true;
}

int run(const Arguments& a) {
  EvalOptions options;
  options.ate_align = parse_align_method(a.align);
  options.nees_align = parse_align_method(a.nees_align);
  options.rpe_lengths_m = a.rpe_lengths;
  options.max_gt_gap_s = a.max_gt_gap;
  options.tolerate_malformed = a.tolerate_malformed;

  std::vector<RunInputs> runs = collect_runs(a);
  make_names_unique(runs);
  std::vector<RunResult> results;
  for (const auto& inputs : runs) {
    try {
      results.push_back(evaluate_run(inputs, options));
    } catch (const EvalError& e) {
      throw EvalError((inputs.name.empty() || inputs.name == a.name ? "" : "run " + inputs.name + ": ") + e.what());
    }
  }
  const Aggregate total = aggregate(results);
  for (const auto& r : results) print_run_report(std::cout, r, options);
  if (results.size() > 1) {
    std::cout << "\n";
    print_multi_run_table(std::cout, results, total);
  }
  if (!a.json.empty()) write_json_file(a.json, results, total, options);
  if (!a.plots.empty() && !make_plots(a, results, options)) return 3;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"lic-eval: ATE, RPE, NEES and calibration errors of licd trajectories"};
  app.set_version_flag("--version", licd::version_text("lic-eval"));
  Arguments a;
  app.add_option("--groundtruth", a.groundtruth, "ground truth, TUM (t x y z qx qy qz qw)");
  auto* estimate = app.add_option("--estimate", a.estimates,
                                  "estimate EST.txt, TUM (several files: one run each)");
  app.add_option("--covariance", a.covariances,
                 "COV.txt: t + 6x6 (orientation, position) covariance (one per --estimate)");
  app.add_option("--calibration", a.calibrations,
                 "CALIB.txt: calibration estimates over time (one per --estimate)");
  app.add_option("--true-calibration", a.true_calibration, "calibration.yaml: true calibration");
  auto* runs = app.add_option("--runs", a.runs,
                              "multi-run mode: run directories with EST.txt [COV.txt CALIB.txt "
                              "groundtruth.txt calibration.yaml]");
  runs->excludes(estimate);
  app.add_option("--align", a.align, "ATE alignment: posyaw, se3, sim3, none, first")
      ->check(CLI::IsMember({"posyaw", "se3", "sim3", "none", "first"}));
  app.add_option("--nees-align", a.nees_align,
                 "alignment before NEES: first (posyaw on the first pose), none, posyaw, se3")
      ->check(CLI::IsMember({"first", "none", "posyaw", "se3"}));
  app.add_option("--rpe-lengths", a.rpe_lengths, "RPE segment lengths in m (default 8..40 m or "
                                                 "10..50 % of short trajectories)")
      ->check(CLI::PositiveNumber);
  app.add_option("--max-gt-gap", a.max_gt_gap, "largest ground-truth gap to interpolate over, s")
      ->check(CLI::PositiveNumber);
  app.add_flag("--tolerate-malformed", a.tolerate_malformed,
               "skip and count malformed lines instead of failing");
  app.add_option("--name", a.name, "label of a single run");
  app.add_option("--plots", a.plots, "write PNG plots (and their CSV data) to this directory");
  app.add_option("--json", a.json, "write the figures as JSON to this file");
  app.add_option("--python", a.python, "Python interpreter with matplotlib");
  app.add_option("--plot-script", a.plot_script, "path of plot_eval.py");
  CLI11_PARSE(app, argc, argv);

  if (a.runs.empty() && (a.groundtruth.empty() || a.estimates.empty())) {
    std::cerr << "lic-eval: error: give --groundtruth and --estimate, or --runs DIR...\n";
    return 2;
  }
  for (const auto* list : {&a.covariances, &a.calibrations}) {
    if (!list->empty() && list->size() != a.estimates.size()) {
      std::cerr << "lic-eval: error: give one --covariance/--calibration per --estimate ("
                << a.estimates.size() << " estimates, " << list->size() << " files)\n";
      return 2;
    }
  }
  if (!a.calibrations.empty() && a.true_calibration.empty()) {
    std::cerr << "lic-eval: error: --calibration needs --true-calibration\n";
    return 2;
  }
  try {
    return run(a);
  } catch (const std::exception& e) {
    std::cerr << "lic-eval: error: " << e.what() << "\n";
    return 1;
  }
}
