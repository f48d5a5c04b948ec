# tools/sim: lic-sim, the wire-level simulator, and its library licd_sim.
add_library(licd_sim STATIC
  src/bspline.cpp
  src/motion.cpp
  src/texture.cpp
  src/world.cpp
  src/raycast.cpp
  src/imu_synth.cpp
  src/lidar_synth.cpp
  src/calibration.cpp
  src/camera_render.cpp
  src/scenario.cpp
  src/streams.cpp
  src/outputs.cpp
  src/live.cpp
  src/real_imu.cpp
  src/faults.cpp
)
add_library(licd::sim ALIAS licd_sim)
target_include_directories(licd_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(licd_sim PUBLIC licd::core licd::toolkit licd::vlp16 licd::xsens licd::recording yaml-cpp)
licd_set_warnings(licd_sim)

add_executable(lic-sim app/main.cpp)
target_link_libraries(lic-sim PRIVATE licd::sim licd::version CLI11::CLI11)
licd_set_warnings(lic-sim)
install(TARGETS lic-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
