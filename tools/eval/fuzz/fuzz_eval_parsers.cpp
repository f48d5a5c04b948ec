// libFuzzer target: the lic-eval readers (COV.txt, CALIB.txt, calibration.yaml, EuRoC
// ground-truth CSV) on arbitrary
// bytes must reject garbage with a counted error or an exception, never crash.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include "licd/eval/calibration.hpp"
#include "licd/eval/nees.hpp"
#include "licd/tools/groundtruth_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  {
    std::istringstream in(text);
    const auto read = licd::eval::parse_covariance(in);
    for (const auto& c : read.covariances) {
      if (!c.P.allFinite()) __builtin_trap();
    }
  }
  {
    std::istringstream in(text);
    licd::eval::parse_calibration(in);
  }
  {
    std::istringstream in(text);
    const auto read = licd::tools::parse_euroc_groundtruth(in);
    for (const auto& p : read.poses) {
      if (!p.p_IinG.allFinite() || std::abs(p.q_ItoG.norm() - 1.0) > 1e-6) __builtin_trap();
    }
  }
  try {
    licd::eval::parse_true_calibration(text);
  } catch (const std::runtime_error&) {
  }
  return 0;
}
