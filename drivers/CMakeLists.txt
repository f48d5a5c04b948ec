# Drivers: wire formats and device I/O. Each library depends only on licd_core
# (measurement types) and, where needed, on licd_driver_common; never on the daemon.
add_subdirectory(common)     # licd_driver_common: clock translation, byte helpers
add_subdirectory(vlp16)      # licd_vlp16: Velodyne VLP-16 / Puck Hi-Res
add_subdirectory(xsens)      # licd_xsens: Xsens MTi Xbus / MTData2
add_subdirectory(camera)     # licd_camera_io: V4L2 and EuRoC image sources (OpenCV inside)
add_subdirectory(bag)        # licd_bag: ROS 1 / ROS 2 bags (MCAP, sqlite3), ROS message decoding
add_subdirectory(recording)  # licd_recording: recording directories, pcap, replay, bags; TUM trajectories

# Umbrella target for the daemon and tools.
add_library(licd_drivers INTERFACE)
add_library(licd::drivers ALIAS licd_drivers)
target_link_libraries(licd_drivers INTERFACE
  licd_driver_common licd_vlp16 licd_xsens licd_camera_io licd_bag licd_recording licd_trajectory_io)
