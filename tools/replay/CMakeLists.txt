# tools/replay: lic-replay, the offline runner of the estimator over a recording.
add_executable(lic-replay main.cpp lidar_summary.cpp stats_writer.cpp)
target_link_libraries(lic-replay PRIVATE licd::pipeline licd::daemon_support licd::recording licd::core licd::eval licd::toolkit
                                         licd::version CLI11::CLI11 yaml-cpp)
target_include_directories(lic-replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
licd_set_warnings(lic-replay)
install(TARGETS lic-replay RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
