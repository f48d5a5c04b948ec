// lic-observability: builds the observability matrix of the LiDAR-IMU system with plane
// features (paper Sec. IV, Eq. (16)) for a motion and plane set, and prints its rank, nullspace
// dimension and unobservable directions.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <string>

#include "licd/observability/report.hpp"
#include "licd/version.hpp"

int main(int argc, char** argv) {
  using namespace licd::observability;
  CLI::App app{
      "Observability analysis of the LiDAR-IMU system with planes (LIC-Fusion 2.0 Sec. IV)"};
  app.set_version_flag("--version", licd::version_text("lic-observability"));
  std::string motion_name = "generic", planes_name = "1", mode = "analytic";
  double duration = 10.0, tol = -1.0;
  bool json = false, cross_check = false;
  app.add_option("--motion", motion_name,
                 "generic|translation|one-axis|one-axis-perp|const-vel|const-acc|yaw-only|"
                 "normal-axis")
      ->capture_default_str();
  app.add_option("--planes", planes_name, "1|parallel|3")->capture_default_str();
  app.add_option("--duration", duration, "trajectory length, s (scans at 10 Hz)")
      ->check(CLI::Range(0.3, 600.0))
      ->capture_default_str();
  app.add_option("--mode", mode,
                 "analytic (closed-form H, estimator Phi) | numerical "
                 "(finite differences of measurement o IMU flow)")
      ->check(CLI::IsMember({"analytic", "numerical"}))
      ->capture_default_str();
  app.add_option("--tol", tol,
                 "rank threshold relative to the largest singular value (default 1e-12 "
                 "analytic, 1e-6 numerical)")
      ->check(CLI::Range(1e-15, 1e-1));
  app.add_flag("--cross-check", cross_check, "also build M the other way and compare");
  app.add_flag("--json", json, "print one JSON object instead of text");
  CLI11_PARSE(app, argc, argv);

  MotionKind motion{};
  PlaneSet planes{};
  if (!parse_motion_kind(motion_name, motion)) {
    std::cerr << "lic-observability: unknown motion '" << motion_name << "'\n";
    return 2;
  }
  if (!parse_plane_set(planes_name, planes)) {
    std::cerr << "lic-observability: unknown plane set '" << planes_name << "'\n";
    return 2;
  }
  if (tol < 0) tol = mode == "numerical" ? kNumericalTolerance : kAnalyticTolerance;
  const CaseResult r = run_case(motion, planes, duration, mode, tol, cross_check);
  std::cout << (json ? json_report(r) : text_report(r));
  return 0;
}
