# licd_pipeline: the measurement pipeline shared by lic-replay and licd: recording / live bytes
# -> decoders (Xsens, VLP-16 sweeps) and the camera's KLT front end -> Estimator::feed_*.
add_library(licd_pipeline STATIC
  src/imu_input.cpp
  src/lidar_input.cpp
  src/camera_front_end.cpp
  src/recording_decoder.cpp
  src/recording_pipeline.cpp
)
add_library(licd::pipeline ALIAS licd_pipeline)
target_include_directories(licd_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(licd_pipeline PUBLIC licd::core licd::vision licd::recording licd::xsens licd::vlp16
                                           licd::driver_common licd::camera_io licd::daemon_support)
licd_set_warnings(licd_pipeline)
