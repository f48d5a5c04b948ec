# tests/estimator
licd_add_test(test_estimator_state SOURCES test_state.cpp LIBS licd::core)
licd_add_test(test_estimator_propagation SOURCES test_propagation.cpp LIBS licd::core)
licd_add_test(test_estimator_update SOURCES test_update.cpp LIBS licd::core)
licd_add_test(test_estimator_initialization SOURCES test_initialization.cpp LIBS licd::core)
licd_add_test(test_estimator_motion_init SOURCES test_motion_init.cpp LIBS licd::core)
licd_add_test(test_estimator_camera SOURCES test_camera_updates.cpp LIBS licd::core)
licd_add_test(test_estimator_config SOURCES test_config.cpp LIBS licd::core)
licd_add_test(test_estimator_end_to_end SOURCES test_estimator.cpp LIBS licd::core)
if(TARGET lic-replay)
  licd_add_test(test_lic_replay SOURCES test_replay.cpp
                LIBS licd::recording licd::xsens licd::toolkit)
  target_compile_definitions(test_lic_replay PRIVATE LICD_REPLAY_EXE="$<TARGET_FILE:lic-replay>")
  add_dependencies(test_lic_replay lic-replay)
endif()
licd_add_test(test_estimator_lidar SOURCES test_estimator_lidar.cpp LIBS licd::core)
# End-to-end LiDAR-inertial: lic-sim (room, 15 s, no camera) -> lic-replay imu,lidar -> lic-eval.
if(TARGET lic-replay AND TARGET lic-sim AND TARGET lic-eval AND LICD_PYTHON3)
  add_test(NAME test_lidar_replay_end_to_end
           COMMAND ${LICD_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/e2e_lidar_replay.py
                   $<TARGET_FILE:lic-sim> $<TARGET_FILE:lic-replay> $<TARGET_FILE:lic-eval>
                   ${CMAKE_CURRENT_BINARY_DIR}/e2e_lidar 0.05)  # measured 0.011 m (seed 3)
  set_tests_properties(test_lidar_replay_end_to_end PROPERTIES TIMEOUT 120)
  # The corridor (only parallel planes): LIC stays accurate, LI drifts but stays finite.
  add_test(NAME test_corridor_end_to_end
           COMMAND ${LICD_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/e2e_corridor.py
                   $<TARGET_FILE:lic-sim> $<TARGET_FILE:lic-replay> $<TARGET_FILE:lic-eval>
                   ${CMAKE_CURRENT_BINARY_DIR}/e2e_corridor
                   ${LICD_SHARED_DATA_DIR}/trajectories/tum_corridor1.txt)
  set_tests_properties(test_corridor_end_to_end PROPERTIES TIMEOUT 240 SKIP_RETURN_CODE 77)
endif()
# Start in motion and recovery after lic-sim --fault imu-gap@7+1, through lic-replay and licd --replay.
if(TARGET lic-replay AND TARGET lic-sim AND TARGET lic-eval AND TARGET licd AND LICD_PYTHON3)
  add_test(NAME test_motion_init_end_to_end
           COMMAND ${LICD_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/e2e_motion_init.py
                   $<TARGET_FILE:lic-sim> $<TARGET_FILE:lic-replay> $<TARGET_FILE:lic-eval> $<TARGET_FILE:licd>
                   ${CMAKE_CURRENT_BINARY_DIR}/e2e_motion_init)
  set_tests_properties(test_motion_init_end_to_end PROPERTIES TIMEOUT 240)
endif()
