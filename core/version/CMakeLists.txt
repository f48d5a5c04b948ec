# licd_version: what every executable's --version prints: the project version (CMake), the git
# commit and the build type. The version and build type are fixed when CMake configures
# (build_info.cpp.in); the commit is read at every build by cmake/LicdGitCommit.cmake, which
# rewrites git_commit.cpp only when the commit (or the tree's dirty state) changed, so a build
# without a new commit recompiles and relinks nothing; after a commit one small file
# recompiles and the executables (not the tests, which do not link this) relink.
# A source tree without git (a tarball) reports LICD_GIT_COMMIT, or "unknown".
set(LICD_GIT_COMMIT "" CACHE STRING "Commit to report when the source tree is not a git checkout")
set(licd_build_type "${CMAKE_BUILD_TYPE}")
if(licd_build_type STREQUAL "")
  set(licd_build_type "none")
endif()
configure_file(src/build_info.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp @ONLY)

set(licd_git_commit_cpp ${CMAKE_CURRENT_BINARY_DIR}/git_commit.cpp)
add_custom_target(licd_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${licd_git_commit_cpp}
          -DFALLBACK=${LICD_GIT_COMMIT} -P ${PROJECT_SOURCE_DIR}/cmake/LicdGitCommit.cmake
  BYPRODUCTS ${licd_git_commit_cpp}
  VERBATIM)

add_library(licd_version STATIC src/version.cpp ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp ${licd_git_commit_cpp})
add_library(licd::version ALIAS licd_version)
add_dependencies(licd_version licd_git_commit)
target_include_directories(licd_version PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
licd_set_warnings(licd_version)
