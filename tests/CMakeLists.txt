find_package(GTest REQUIRED)
include(GoogleTest)

# Third-party captures live next to the repository, never inside it. Tests that need them
# skip with a message when the directory is absent.
set(LICD_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Directory with the shared real captures (VLP-16, Xsens, trajectories)")

# licd_add_test(<name> SOURCES <files...> LIBS <targets...>)
function(licd_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE LICD_SHARED_DATA_DIR="${LICD_SHARED_DATA_DIR}"
                                             LICD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  licd_set_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

foreach(area core estimator lidar vision vlp16 xsens camera recording sim eval tools daemon version
             observability replay robustness bags)
  add_subdirectory(${area})
endforeach()
