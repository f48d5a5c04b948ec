// ReplaySource: format detection and the EuRoC/ASL dataset reader, on the real EuRoC slice
// (written by the dataset's authors, ../shared/data/real/euroc_V1_01_micro) and on small
// damaged folders.
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "licd/drivers/camera/euroc.hpp"
#include "licd/drivers/recording/euroc_dataset.hpp"
#include "licd/drivers/recording/recording.hpp"
#include "licd/drivers/recording/replay_source.hpp"
#include "temp_dir.hpp"

namespace licd::recording {
namespace {

const std::filesystem::path kSlice = std::filesystem::path(LICD_SHARED_DATA_DIR) / "real" / "euroc_V1_01_micro";

#define SKIP_WITHOUT_SLICE()                                                                  \
  if (!std::filesystem::is_directory(kSlice / "mav0")) {                                      \
    GTEST_SKIP() << "the real EuRoC slice is absent: " << kSlice.string() << " (shared data)"; \
  }

void write_text(const std::filesystem::path& file, const std::string& text) {
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file, std::ios::binary) << text;
}

GrayImage flat_image(std::uint8_t value) {
  auto pixels = std::make_shared<std::vector<std::uint8_t>>(16 * 12, value);
  return GrayImage{16, 12, 16, pixels};
}

// A small mav0 folder: 1 kHz-ish IMU rows with the given extra text, two images.
void write_small_dataset(const std::filesystem::path& mav0, const std::string& extra_imu_rows) {
  std::string csv = "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y,w_RS_S_z,a_RS_S_x [m s^-2],a_RS_S_y,a_RS_S_z\n";
  for (int i = 0; i < 10; ++i) {
    csv += std::to_string(1'000'000'000 + i * 5'000'000) + ",0.01,0.02,0.03,0.1,0.2," + std::to_string(9.8 + i) + "\n";
  }
  write_text(mav0 / "imu0" / "data.csv", csv + extra_imu_rows);
  camera::EurocWriter cam(mav0 / "cam0");
  cam.write(1'010'000'000, flat_image(10));
  cam.write(1'020'000'000, flat_image(20));
  cam.close();
}

TEST(ReplaySource, DetectsTheFormatFromThePath) {
  TempDir dir;
  const auto rec = dir.path() / "rec";
  std::filesystem::create_directories(rec);
  Manifest m;
  m.imu = ImuStream{};
  write_manifest(rec, m);
  write_small_dataset(dir.path() / "V1" / "mav0", "");
  EXPECT_EQ(detect_replay_format(rec), "licd-recording");
  EXPECT_EQ(detect_replay_format(dir.path() / "V1"), "euroc");
  EXPECT_EQ(detect_replay_format(dir.path() / "V1" / "mav0"), "euroc");
  EXPECT_EQ(detect_replay_format(dir.path()), "");
  EXPECT_EQ(open_replay_source(rec)->contents().format, "licd-recording");
  EXPECT_EQ(open_replay_source(dir.path() / "V1")->contents().format, "euroc");
  try {
    open_replay_source(dir.path());
    FAIL() << "an empty folder is no replay source";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(dir.path().string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("EuRoC"), std::string::npos) << e.what();
  }
  EXPECT_THROW(open_replay_source(dir.path() / "absent"), std::runtime_error);
}

TEST(EurocSource, MergesImuAndImagesInStampOrderWithStampsAsTimes) {
  TempDir dir;
  write_small_dataset(dir.path() / "mav0", "");
  const auto source = open_replay_source(dir.path());
  EXPECT_FALSE(source->contents().has_arrival_times);
  EXPECT_TRUE(source->contents().imu);
  ASSERT_EQ(source->contents().cameras.size(), 1u);
  std::vector<Event> events;
  while (auto e = source->next()) events.push_back(std::move(*e));
  ASSERT_EQ(events.size(), 12u);
  std::int64_t last = 0;
  for (const auto& e : events) {
    EXPECT_GE(e.arrival_ns, last);
    last = e.arrival_ns;
    if (e.kind == Event::ImuDecoded) {
      EXPECT_EQ(e.imu.stamp.sensor_ns, e.arrival_ns);
      EXPECT_EQ(e.imu.stamp.host_ns, e.arrival_ns);
    } else {
      ASSERT_EQ(e.kind, Event::CameraImage);
      EXPECT_EQ(e.frame.stamp.host_ns, e.arrival_ns);
    }
  }
  // The image at 1.010 s comes after the IMU sample of the same stamp.
  EXPECT_EQ(events[2].kind, Event::ImuDecoded);
  EXPECT_EQ(events[2].arrival_ns, 1'010'000'000);
  EXPECT_EQ(events[3].kind, Event::CameraImage);
  EXPECT_DOUBLE_EQ(events[0].imu.w_m.y(), 0.02);
  EXPECT_DOUBLE_EQ(events[0].imu.a_m.z(), 9.8);
  EXPECT_EQ(source->stats().imu_records, 10u);
  EXPECT_EQ(source->stats().camera_frames, 2u);
  // No sensor.yaml: counted, and the source has no calibration to offer.
  EXPECT_EQ(source->stats().unreadable_files, 2u);
  EXPECT_FALSE(source->contents().calibration.camera.has_value());
  EXPECT_FALSE(source->contents().calibration.imu_noise.has_value());
}

TEST(EurocSource, DamagedImuRowsAreCountedAndTheRestReplayed) {
  TempDir dir;
  write_small_dataset(dir.path() / "mav0",
                      "1060000000,1,2,3\n"                     // too few columns
                      "abc,1,2,3,4,5,6\n"                      // no stamp
                      "1065000000,nan,0,0,0,0,9.8\n"           // not finite
                      "1001000000,0,0,0,0,0,9.8\n"             // out of order: sorted in
                      "1070000000,0,0,0,0,0,9.8,extra,cols\n"  // extra columns: used
  );
  std::filesystem::remove(dir.path() / "mav0" / "cam0" / "data" / "1020000000.png");
  const auto source = open_replay_source(dir.path() / "mav0");
  std::vector<std::int64_t> imu_stamps;
  int frames = 0;
  while (auto e = source->next()) {
    if (e->kind == Event::ImuDecoded) imu_stamps.push_back(e->imu.stamp.sensor_ns);
    if (e->kind == Event::CameraImage) ++frames;
  }
  EXPECT_EQ(imu_stamps.size(), 12u);
  EXPECT_TRUE(std::is_sorted(imu_stamps.begin(), imu_stamps.end()));
  EXPECT_EQ(source->stats().malformed_records, 3u);
  EXPECT_EQ(source->stats().out_of_order, 1u);
  EXPECT_EQ(frames, 1);
  EXPECT_EQ(source->stats().camera.missing_images, 1u);
  EXPECT_FALSE(source->stats().errors.empty());
}

TEST(EurocSource, WithoutImuDataItIsAClearError) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "mav0" / "imu0");
  write_text(dir.path() / "mav0" / "cam0" / "data.csv", "#timestamp [ns],filename\n");
  EXPECT_THROW(open_replay_source(dir.path()), std::runtime_error);
}

TEST(EurocSensorYaml, ReadsCameraModelsAndImuNoiseAndNamesBadKeys) {
  const std::string tumvi_cam =
      "%YAML:1.0\nsensor_type: camera\nT_BS:\n  cols: 4\n  rows: 4\n"
      "  data: [0, -1, 0, 0.1,  1, 0, 0, 0.2,  0, 0, 1, 0.3,  0, 0, 0, 1]\n"
      "rate_hz: 20\nresolution: [512, 512]\ncamera_model: pinhole\n"
      "intrinsics: [190.97, 190.97, 254.93, 256.89]\ndistortion_model: equidistant\n"
      "distortion_coefficients: [0.0034, 0.0007, -0.0020, 0.0002]\n";
  const EurocCameraSensor cam = parse_euroc_camera_yaml(tumvi_cam);
  EXPECT_EQ(cam.intrinsics.distortion_model, DistortionModel::Equidistant);
  EXPECT_EQ(cam.intrinsics.width, 512);
  EXPECT_DOUBLE_EQ(cam.intrinsics.cx, 254.93);
  EXPECT_DOUBLE_EQ(cam.intrinsics.distortion[2], -0.0020);
  EXPECT_DOUBLE_EQ(cam.T_BS(0, 3), 0.1);
  EXPECT_DOUBLE_EQ(cam.rate_hz, 20.0);

  // Kalibr imu.yaml: the same noise keys, update_rate, no T_BS.
  const EurocImuSensor kalibr = parse_euroc_imu_yaml(
      "accelerometer_noise_density: 0.0028\naccelerometer_random_walk: 0.00086\n"
      "gyroscope_noise_density: 0.00016\ngyroscope_random_walk: 0.000022\nrostopic: /imu0\nupdate_rate: 200.0\n");
  ASSERT_TRUE(kalibr.noise.has_value());
  EXPECT_DOUBLE_EQ(kalibr.noise->accel_random_walk, 0.00086);
  EXPECT_DOUBLE_EQ(kalibr.noise->gyro_noise_density, 0.00016);
  EXPECT_DOUBLE_EQ(kalibr.rate_hz, 200.0);
  EXPECT_TRUE(kalibr.T_BS.isIdentity());

  auto message = [](auto&& parse) -> std::string {
    try {
      parse();
    } catch (const EurocError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message([] { parse_euroc_camera_yaml("intrinsics: [1, 2, 3]\nresolution: [4, 4]\n", "c.yaml"); }).find("c.yaml: key 'intrinsics'"), std::string::npos);
  EXPECT_NE(message([] { parse_euroc_camera_yaml("intrinsics: [1, 1, 1, 1]\nresolution: [4, 4]\ndistortion_model: ocam\n"); }).find("ocam"), std::string::npos);
  EXPECT_NE(message([] { parse_euroc_imu_yaml("gyroscope_noise_density: 1e-4\n"); }).find("together"), std::string::npos);
  EXPECT_NE(message([] { parse_euroc_imu_yaml("T_BS: {data: [1, 2]}\n", "i.yaml"); }).find("T_BS.data"), std::string::npos);
  EXPECT_NE(message([] { parse_euroc_imu_yaml("[not, a, map]"); }).find("mapping"), std::string::npos);
}

TEST(EurocSource, ReadsTheRealV1_01SliceWithItsCalibration) {
  SKIP_WITHOUT_SLICE();
  const auto source = open_replay_source(kSlice);
  const SourceContents& c = source->contents();
  EXPECT_EQ(c.format, "euroc");
  EXPECT_DOUBLE_EQ(c.imu_rate_hz, 200.0);
  ASSERT_TRUE(c.calibration.imu_noise.has_value());
  EXPECT_DOUBLE_EQ(c.calibration.imu_noise->gyro_noise_density, 1.6968e-04);
  EXPECT_DOUBLE_EQ(c.calibration.imu_noise->accel_random_walk, 3.0e-3);
  ASSERT_TRUE(c.calibration.camera.has_value());
  EXPECT_DOUBLE_EQ(c.calibration.camera->fx, 458.654);
  EXPECT_EQ(c.calibration.camera->distortion_model, DistortionModel::RadialTangential);
  EXPECT_DOUBLE_EQ(c.calibration.camera->distortion[0], -0.28340811);
  ASSERT_EQ(c.cameras.size(), 1u);
  EXPECT_EQ(c.cameras[0].width, 752);
  // T_BS of cam0 (IMU = body): R_CtoI is its rotation, the camera's origin its translation.
  ASSERT_TRUE(c.calibration.camera_imu.has_value());
  const Eigen::Matrix3d R_CtoI = c.calibration.camera_imu->R_ItoC.transpose();
  EXPECT_NEAR(R_CtoI(0, 1), -0.999880929698, 1e-6);
  EXPECT_NEAR(R_CtoI(1, 0), 0.999557249008, 1e-6);
  const Eigen::Vector3d p_CinI = -R_CtoI * c.calibration.camera_imu->p_IinC;
  EXPECT_NEAR(p_CinI.x(), -0.0216401454975, 1e-9);
  EXPECT_NEAR(p_CinI.y(), -0.064676986768, 1e-9);

  std::uint64_t imu = 0, frames = 0;
  std::int64_t last = 0, first_image = 0, last_image = 0;
  while (auto e = source->next()) {
    ASSERT_GE(e->arrival_ns, last);
    last = e->arrival_ns;
    if (e->kind == Event::ImuDecoded) ++imu;
    if (e->kind == Event::CameraImage) {
      if (frames++ == 0) first_image = e->arrival_ns;
      last_image = e->arrival_ns;
      EXPECT_EQ(e->frame.image.width, 752);
    }
  }
  // The README: 29,120 IMU samples at 200 Hz, 95 images at 20 Hz from 1403715273.262 s.
  EXPECT_EQ(imu, 29120u);
  EXPECT_EQ(frames, 95u);
  EXPECT_EQ(first_image, 1403715273262142976);
  EXPECT_NEAR(static_cast<double>(last_image - first_image) * 1e-9, 4.7, 1e-3);
  EXPECT_EQ(source->stats().malformed_records, 0u);
  EXPECT_TRUE(source->stats().errors.empty());
}

}  // namespace
}  // namespace licd::recording
