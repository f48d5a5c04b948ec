# licd_toolkit: helpers shared by the command-line tools (trajectory files, ...).
add_library(licd_toolkit STATIC
  src/trajectory_io.cpp
  src/groundtruth_io.cpp
)
add_library(licd::toolkit ALIAS licd_toolkit)
target_include_directories(licd_toolkit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(licd_toolkit PUBLIC licd::core)
licd_set_warnings(licd_toolkit)
