# licd_vision: the visual front end (corner grid, KLT tracking, epipolar RANSAC, reference
# patches). OpenCV stays inside its .cpp files; the headers expose Eigen/POD types. (The feature
# database and triangulation, which the estimator uses, are in licd_core.)

# Debian ships the OpenCV module packages without OpenCVConfig.cmake (that comes with the
# libopencv-dev metapackage), so fall back to locating the headers and libraries directly.
if(NOT TARGET licd_opencv)
  find_package(OpenCV QUIET COMPONENTS core imgproc video calib3d features2d)
  add_library(licd_opencv INTERFACE)
  if(OpenCV_FOUND)
    target_include_directories(licd_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
    target_link_libraries(licd_opencv INTERFACE ${OpenCV_LIBS})
  else()
    find_path(LICD_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
    target_include_directories(licd_opencv SYSTEM INTERFACE ${LICD_OPENCV_INCLUDE_DIR})
    foreach(module calib3d features2d video imgproc core)
      find_library(LICD_OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
      target_link_libraries(licd_opencv INTERFACE ${LICD_OPENCV_${module}_LIBRARY})
    endforeach()
  endif()
  add_library(licd::opencv ALIAS licd_opencv)
endif()

add_library(licd_vision STATIC
  src/epipolar_ransac.cpp
  src/corner_grid.cpp
  src/klt_tracker.cpp
  src/reference_patch.cpp
)
add_library(licd::vision ALIAS licd_vision)
target_include_directories(licd_vision PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(licd_vision PUBLIC licd::core PRIVATE licd::opencv)
licd_set_warnings(licd_vision)
