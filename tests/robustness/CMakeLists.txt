# tests/robustness: the fault classes of issue 15 (docs/robustness.md lists each with its test).
licd_add_test(test_robustness_units SOURCES test_config_faults.cpp test_recording_faults.cpp test_stream_faults.cpp
  LIBS licd::daemon_support licd::outputs licd::recording licd::xsens licd::vlp16 licd::core)
# licd itself: damaged replays, signals, a full disk, a second instance, READY.
licd_add_test(test_robustness_licd SOURCES test_licd_faults.cpp
  LIBS licd::daemon_support licd::outputs licd::recording licd::xsens licd::vlp16)
target_include_directories(test_robustness_licd PRIVATE ${PROJECT_SOURCE_DIR}/tests/daemon ${PROJECT_SOURCE_DIR}/tests/vlp16)
target_compile_definitions(test_robustness_licd PRIVATE LICD_EXE="$<TARGET_FILE:licd>")
add_dependencies(test_robustness_licd licd)
if(TARGET lic-replay)
  target_compile_definitions(test_robustness_licd PRIVATE LICD_REPLAY_EXE="$<TARGET_FILE:lic-replay>")
  add_dependencies(test_robustness_licd lic-replay)
endif()
