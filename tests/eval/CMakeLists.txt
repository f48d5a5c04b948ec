# tests/eval: lic-eval's algorithms, file formats and command line.
licd_add_test(test_eval_metrics SOURCES test_alignment_metrics.cpp LIBS licd::eval)
licd_add_test(test_eval_nees SOURCES test_nees_calibration.cpp LIBS licd::eval)
licd_add_test(test_lic_eval_cli SOURCES test_lic_eval_cli.cpp LIBS licd::eval)
add_dependencies(test_lic_eval_cli lic-eval)
target_compile_definitions(test_lic_eval_cli PRIVATE LICD_EVAL_EXE="$<TARGET_FILE:lic-eval>"
                                                     LICD_EVAL_PYTHON="${LICD_PYTHON3}")

# The Monte-Carlo runner on a tiny table (2 seeds x 12 s, six configurations), then the per-stage
# runtime statistics of one of its runs (lic-replay --stats-out, runtime_report.py).
if(TARGET lic-replay AND TARGET lic-sim AND TARGET lic-eval AND LICD_PYTHON3)
  set(LICD_MC_SMOKE_DIR ${CMAKE_CURRENT_BINARY_DIR}/montecarlo_smoke)
  add_test(NAME test_montecarlo_smoke
           COMMAND ${LICD_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/e2e_montecarlo.py table ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR} ${LICD_MC_SMOKE_DIR}
                   ${LICD_SHARED_DATA_DIR}/trajectories/euroc_V1_01_easy.txt)
  set_tests_properties(test_montecarlo_smoke PROPERTIES TIMEOUT 300 FIXTURES_SETUP montecarlo_smoke)
  add_test(NAME test_runtime_stats
           COMMAND ${LICD_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/e2e_montecarlo.py runtime ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR} ${LICD_MC_SMOKE_DIR})
  set_tests_properties(test_runtime_stats PROPERTIES TIMEOUT 120 FIXTURES_REQUIRED montecarlo_smoke)
endif()
# Degenerate motion (yaw only), LiDAR-inertial with online calibration from perturbed values:
# every LiDAR-IMU calibration component converges except p_IinL.z (2 seeds x 40 s).
if(TARGET lic-replay AND TARGET lic-sim AND TARGET lic-eval AND LICD_PYTHON3)
  add_test(NAME test_degenerate_calibration
           COMMAND ${LICD_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/e2e_degenerate_calibration.py ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/degenerate
                   ${LICD_SHARED_DATA_DIR}/trajectories/euroc_V1_01_easy.txt 2 40)
  set_tests_properties(test_degenerate_calibration PROPERTIES TIMEOUT 300)
endif()
