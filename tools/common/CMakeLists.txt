# licd_toolkit: helpers shared by the command-line tools (ground-truth files). The TUM trajectory
# format moved below the daemon (drivers/recording, licd::trajectory_io);
# licd/tools/trajectory_io.hpp keeps the tools' spelling (licd::tools::StampedPose, ...) as
# aliases of it.
add_library(licd_toolkit STATIC
  src/groundtruth_io.cpp
)
add_library(licd::toolkit ALIAS licd_toolkit)
target_include_directories(licd_toolkit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(licd_toolkit PUBLIC licd::core licd::trajectory_io)
licd_set_warnings(licd_toolkit)
