# tests/replay: lic-sim -> lic-replay -> lic-eval end to end (camera + IMU).
if(TARGET lic-replay AND TARGET lic-sim)
  licd_add_test(test_sim_replay_eval SOURCES test_sim_replay_eval.cpp LIBS licd::eval)
  target_compile_definitions(test_sim_replay_eval PRIVATE LICD_SIM_EXE="$<TARGET_FILE:lic-sim>"
                                                          LICD_REPLAY_EXE="$<TARGET_FILE:lic-replay>")
  add_dependencies(test_sim_replay_eval lic-sim lic-replay)
endif()
# The real EuRoC V1_01 slice: static initialization, KLT on real images, no false motion.
licd_add_test(test_euroc_real SOURCES test_euroc_real.cpp LIBS licd::pipeline licd::toolkit)
