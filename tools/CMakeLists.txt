# Command-line tools: simulator, inspection, replay, evaluation, benchmarks. May use any layer.
add_subdirectory(common)   # licd_toolkit: helpers shared by the tools (the TUM names, from drivers/recording)
add_subdirectory(inspect)  # lic-inspect
add_subdirectory(sim)      # lic-sim and its library
add_subdirectory(replay)   # lic-replay
add_subdirectory(eval)     # lic-eval
add_subdirectory(observability)  # lic-observability: observability matrix, Sec. IV
if(LICD_BUILD_BENCHMARKS)
  add_subdirectory(bench)  # Google Benchmark runners
endif()
