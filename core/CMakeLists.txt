# licd_core: the estimator and its math. Pure computation: no sockets, no threads, no files
# beyond parsing configuration text. Depends on no other licd target.
add_library(licd_core STATIC
  src/so3.cpp
  src/camera_model.cpp
  src/feature_database.cpp
  src/triangulation.cpp
  src/config/map_reader.cpp
  # estimator (issue 4)
  src/estimator/state.cpp
  src/estimator/covariance_ops.cpp
  src/estimator/clone_ops.cpp
  src/estimator/landmark_ops.cpp
  src/estimator/imu_model.cpp
  src/estimator/pose_buffer.cpp
  src/estimator/imu_propagator.cpp
  src/estimator/ekf_update.cpp
  src/estimator/static_initializer.cpp
  src/estimator/motion_initializer.cpp
  src/estimator/zero_velocity.cpp
  src/estimator/estimator_lidar.cpp
  src/estimator/camera_measurement.cpp
  src/estimator/point_updates.cpp
  src/estimator/config.cpp
  src/estimator/config_schema.cpp
  src/estimator/visual_update.cpp
  src/estimator/estimator.cpp
  # lidar (issue 5)
  src/lidar/deskew.cpp
  src/lidar/planar_points.cpp
  src/lidar/plane_geometry.cpp
  src/lidar/plane_tracker.cpp
  src/lidar/plane_update.cpp
  src/lidar/coplanar_tracks.cpp
  src/lidar/plane_degeneracy.cpp
  src/lidar/lidar_updater.cpp
  src/lidar/lidar_options.cpp
  src/lidar/sweep_poses.cpp
)
add_library(licd::core ALIAS licd_core)
target_include_directories(licd_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(licd_core PUBLIC Eigen3::Eigen yaml-cpp PRIVATE Boost::headers)
licd_set_warnings(licd_core)

add_subdirectory(vision)  # licd_vision: the visual front end (OpenCV inside its .cpp files)
add_subdirectory(version)  # licd_version: --version of every executable (version, git commit, build type)
