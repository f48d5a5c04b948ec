# licd_observability: numerical observability analysis of the LiDAR-IMU system with planes
# (paper Sec. IV), and lic-observability, its command line.
add_library(licd_observability STATIC
  src/motion.cpp
  src/plane_system.cpp
  src/observability.cpp
  src/report.cpp
)
add_library(licd::observability ALIAS licd_observability)
target_include_directories(licd_observability PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(licd_observability PUBLIC licd::core Eigen3::Eigen)
licd_set_warnings(licd_observability)

add_executable(lic-observability main.cpp)
target_link_libraries(lic-observability PRIVATE licd::observability licd::version CLI11::CLI11)
licd_set_warnings(lic-observability)
install(TARGETS lic-observability RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
