# licd_driver_common: the host time base and per-sensor clock translation.
add_library(licd_driver_common STATIC
  src/host_clock.cpp
  src/clock_translator.cpp
  src/file_modes.cpp
)
add_library(licd::driver_common ALIAS licd_driver_common)
target_include_directories(licd_driver_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(licd_driver_common PUBLIC licd::core)
licd_set_warnings(licd_driver_common)
