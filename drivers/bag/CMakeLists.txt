# licd_bag: ROS bag containers (ROS 1 bag 2.0, MCAP, rosbag2 sqlite3) and ROS message decoding
# (ROS 1 and CDR) into core's measurement types. Debian's libbz2, liblz4, libzstd, libsqlite3.
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
find_package(BZip2 REQUIRED)
add_library(licd_bag STATIC
  src/bag_reader.cpp
  src/decompress.cpp
  src/mapped_file.cpp
  src/mcap.cpp
  src/ros1_bag.cpp
  src/ros_cursor.cpp
  src/ros_messages.cpp
  src/rosbag2.cpp
)
add_library(licd::bag ALIAS licd_bag)
target_include_directories(licd_bag PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(licd_bag PUBLIC licd::core licd::camera_io
                               PRIVATE yaml-cpp BZip2::BZip2 PkgConfig::LZ4 PkgConfig::ZSTD PkgConfig::SQLITE3)
licd_set_warnings(licd_bag)
