# licd_recording: recording directories (manifest, pcap streams, EuRoC images) and replay
# sources (licd recordings, EuRoC/TUM-VI datasets, ROS bags: bag_source.hpp, containers in
# licd_bag) behind one interface (replay_source.hpp).
find_package(Threads REQUIRED)
add_library(licd_recording STATIC
  src/manifest.cpp
  src/pcap_writers.cpp
  src/recording_reader.cpp
  src/replay_source.cpp
  src/euroc_dataset.cpp
  src/euroc_source.cpp
  src/recorder.cpp
  src/bag_source.cpp
)
add_library(licd::recording ALIAS licd_recording)
target_include_directories(licd_recording PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(licd_recording PUBLIC licd::core licd::driver_common licd::camera_io licd::bag yaml-cpp
                                     PRIVATE PkgConfig::PCAP Threads::Threads)
licd_set_warnings(licd_recording)

# licd_trajectory_io: TUM trajectory files ("t x y z qx qy qz qw"), written by licd and the tools
# and read by lic-eval. Its own small library so that a reader of trajectories links no pcap,
# OpenCV or yaml-cpp.
add_library(licd_trajectory_io STATIC src/trajectory_io.cpp)
add_library(licd::trajectory_io ALIAS licd_trajectory_io)
target_include_directories(licd_trajectory_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(licd_trajectory_io PUBLIC licd::core)
licd_set_warnings(licd_trajectory_io)
