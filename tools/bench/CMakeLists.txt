# tools/bench: Google Benchmark runners (one executable per area).
if(NOT TARGET benchmark::benchmark)
  find_package(benchmark REQUIRED)
endif()

add_executable(bench_vlp16 bench_vlp16.cpp)
target_link_libraries(bench_vlp16 PRIVATE licd::vlp16 benchmark::benchmark)
licd_set_warnings(bench_vlp16)

add_executable(bench_xsens bench_xsens.cpp)
target_link_libraries(bench_xsens PRIVATE licd::xsens benchmark::benchmark)
licd_set_warnings(bench_xsens)

add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE licd::sim benchmark::benchmark)
licd_set_warnings(bench_sim)

# Visual front end per frame (tracking, RANSAC, undistortion); renders its frames like the tests.
add_executable(bench_vision bench_vision.cpp)
target_link_libraries(bench_vision PRIVATE licd::vision licd::opencv benchmark::benchmark)
target_include_directories(bench_vision PRIVATE ${PROJECT_SOURCE_DIR}/tests/vision)
licd_set_warnings(bench_vision)
add_executable(bench_estimator bench_estimator.cpp)
target_link_libraries(bench_estimator PRIVATE licd::core benchmark::benchmark)
target_include_directories(bench_estimator PRIVATE ${PROJECT_SOURCE_DIR}/tests/estimator)
licd_set_warnings(bench_estimator)
add_executable(bench_daemon_outputs bench_daemon_outputs.cpp)
target_link_libraries(bench_daemon_outputs PRIVATE licd::outputs licd::daemon_support benchmark::benchmark)
set_source_files_properties(bench_daemon_outputs.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
licd_set_warnings(bench_daemon_outputs)
add_executable(bench_recording bench_recording.cpp)
target_link_libraries(bench_recording PRIVATE licd::recording benchmark::benchmark)
licd_set_warnings(bench_recording)

# LiDAR pipeline per VLP-16 sweep with a per-stage breakdown; simulated room sweeps as the tests.
add_executable(bench_lidar bench_lidar.cpp)
target_link_libraries(bench_lidar PRIVATE licd::core benchmark::benchmark)
target_include_directories(bench_lidar PRIVATE ${PROJECT_SOURCE_DIR}/tests/lidar)
licd_set_warnings(bench_lidar)

# licd end to end under full load (a recording replayed in real time): latency, CPU, RSS.
add_executable(bench_daemon_load bench_daemon_load.cpp)
target_link_libraries(bench_daemon_load PRIVATE licd::outputs licd::daemon_support licd::recording licd::xsens
                                                benchmark::benchmark)
target_include_directories(bench_daemon_load PRIVATE ${PROJECT_SOURCE_DIR}/tests/daemon)
target_compile_definitions(bench_daemon_load PRIVATE LICD_EXE="$<TARGET_FILE:licd>")
add_dependencies(bench_daemon_load licd)
licd_set_warnings(bench_daemon_load)
