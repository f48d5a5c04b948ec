// Recordings get explicit modes whatever the caller's umask: directories 0750, files 0640.
// Started with umask 000 the files were 0666 and the directories 0777 before.
#include <sys/stat.h>

#include <array>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "licd/drivers/common/file_modes.hpp"
#include "licd/drivers/common/host_clock.hpp"
#include "licd/drivers/recording/recorder.hpp"
#include "temp_dir.hpp"

namespace licd::recording {
namespace {

mode_t mode_of(const std::filesystem::path& p) {
  struct stat st {};
  EXPECT_EQ(::stat(p.c_str(), &st), 0) << p;
  return st.st_mode & 07777;
}

// Sets the umask for the test's scope (and restores it).
class Umask {
 public:
  explicit Umask(mode_t mask) : saved_(::umask(mask)) {}
  ~Umask() { ::umask(saved_); }
  Umask(const Umask&) = delete;
  Umask& operator=(const Umask&) = delete;

 private:
  mode_t saved_;
};

TEST(RecordingFileModes, ARecordingStartedWithUmask000IsNotWorldAccessible) {
  TempDir dir;
  const auto rec = dir.path() / "nested" / "rec";
  const Umask open_umask(000);
  {
    Manifest m;
    m.lidar = LidarStream{};
    m.imu = ImuStream{};
    m.cameras.push_back(CameraStream{"cam0", 8, 6, 20.0, ""});
    Recorder recorder(rec, m);
    const std::array<std::uint8_t, 1206> packet{};
    const std::array<std::uint8_t, 4> chunk{0xFA, 0xFF, 0x36, 0x00};
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(recorder.push_lidar(host_monotonic_ns(), Endpoint{{192, 168, 1, 201}, 2368},
                                      Endpoint{{192, 168, 1, 77}, 2368}, packet));
      EXPECT_TRUE(recorder.push_imu(host_monotonic_ns(), chunk));
      EXPECT_TRUE(recorder.push_camera(1'000'000 * (i + 1),
                                       GrayImage{8, 6, 8, std::make_shared<std::vector<std::uint8_t>>(48, 100)}));
    }
    recorder.close();
  }
  for (const auto& d : {dir.path() / "nested", rec, rec / "cam0", rec / "cam0" / "data"}) {
    EXPECT_EQ(mode_of(d), 0750u) << d;
  }
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(rec)) {
    if (!entry.is_regular_file()) continue;
    ++files;
    EXPECT_EQ(mode_of(entry.path()), 0640u) << entry.path();
  }
  EXPECT_GE(files, 4u + 3u);  // recording.yaml, lidar.pcap, imu.pcap, data.csv, 3 images
}

TEST(RecordingFileModes, ExplicitModesOverrideARestrictiveUmaskToo) {
  TempDir dir;
  const Umask strict(077);
  create_directories_with_mode(dir.path() / "a" / "b");
  create_file_with_mode(dir.path() / "a" / "b" / "f");
  EXPECT_EQ(mode_of(dir.path() / "a"), 0750u);
  EXPECT_EQ(mode_of(dir.path() / "a" / "b" / "f"), 0640u);
  // An existing directory is left alone; an existing file is truncated to the mode asked.
  ::chmod((dir.path() / "a").c_str(), 0700);
  create_directories_with_mode(dir.path() / "a");
  EXPECT_EQ(mode_of(dir.path() / "a"), 0700u);
  EXPECT_THROW(create_file_with_mode(dir.path() / "missing" / "f"), std::filesystem::filesystem_error);
}

}  // namespace
}  // namespace licd::recording
