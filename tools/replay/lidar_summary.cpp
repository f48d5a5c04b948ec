#include "lidar_summary.hpp"

namespace licd::replay {

void LidarUpdateSummary::add(const std::vector<lidar::LidarUpdateStats>& stats) {
  for (const lidar::LidarUpdateStats& st : stats) {
    ++scans;
    processed += st.processed ? 1 : 0;
    msckf_planes += static_cast<std::uint64_t>(st.msckf_planes);
    msckf_tracks += static_cast<std::uint64_t>(st.msckf_tracks);
    slam_planes_used += static_cast<std::uint64_t>(st.slam_planes_used);
    slam_attached_tracks += static_cast<std::uint64_t>(st.slam_attached_tracks);
    slam_planes_inserted += static_cast<std::uint64_t>(st.slam_planes_inserted);
    msckf_rejected_chi2 += static_cast<std::uint64_t>(st.msckf_rejected_chi2);
    update_rows += static_cast<std::uint64_t>(st.update_rows);
    unmeasured_translations += static_cast<std::uint64_t>(st.unmeasured_translations);
    cpu_ms += st.deskew_ms + st.extraction_ms + st.tracking_ms + st.update_ms;
  }
}

void LidarUpdateSummary::print(std::FILE* f) const {
  if (scans == 0) return;
  const double n = static_cast<double>(scans);
  std::fprintf(f,
               "lic-replay: lidar %llu scans (%llu processed), per scan: %.1f MSCKF planes (%.1f tracks), %.1f SLAM "
               "planes used (+%.1f tracks on them), %.2f SLAM planes inserted, %.1f MSCKF chi2 rejections, %.2f "
               "unmeasured translations, %.0f rows, %.1f ms\n",
               static_cast<unsigned long long>(scans), static_cast<unsigned long long>(processed),
               static_cast<double>(msckf_planes) / n, static_cast<double>(msckf_tracks) / n,
               static_cast<double>(slam_planes_used) / n, static_cast<double>(slam_attached_tracks) / n,
               static_cast<double>(slam_planes_inserted) / n, static_cast<double>(msckf_rejected_chi2) / n,
               static_cast<double>(unmeasured_translations) / n, static_cast<double>(update_rows) / n, cpu_ms / n);
}

}  // namespace licd::replay
