# licd_camera_io: camera sources and sinks (EuRoC directories, V4L2) and calibration files.
# OpenCV stays inside this library's .cpp files; its public headers use licd types only.
# Debian ships the OpenCV libraries without the CMake package file unless libopencv-dev (the
# meta package with every module) is installed, so locate the few modules used directly.
find_path(LICD_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
set(licd_camera_opencv_libs)
foreach(module core imgproc imgcodecs videoio)
  find_library(LICD_OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
  list(APPEND licd_camera_opencv_libs ${LICD_OPENCV_${module}_LIBRARY})
endforeach()

find_package(PNG REQUIRED)   # libpng-dev: PNGs decoded without libpng's stderr handler
find_package(ZLIB REQUIRED)  # zlib1g-dev: PNG chunk CRCs checked before decoding

add_library(licd_camera_io STATIC
  src/euroc.cpp
  src/image_io.cpp
  src/image_check.cpp
  src/frame_timing.cpp
  src/v4l2_camera.cpp
  src/kalibr.cpp
)
add_library(licd::camera_io ALIAS licd_camera_io)
target_include_directories(licd_camera_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(licd_camera_io SYSTEM PRIVATE ${LICD_OPENCV_INCLUDE_DIR})
target_link_libraries(licd_camera_io PUBLIC licd::core licd::driver_common
                                     PRIVATE yaml-cpp ${licd_camera_opencv_libs} PNG::PNG ZLIB::ZLIB)
licd_set_warnings(licd_camera_io)
