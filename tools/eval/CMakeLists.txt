# licd_eval: trajectory evaluation (association, alignment, ATE, RPE, NEES, calibration errors).
add_library(licd_eval STATIC
  src/association.cpp
  src/alignment.cpp
  src/metrics.cpp
  src/nees.cpp
  src/calibration.cpp
  src/evaluate.cpp
  src/report.cpp
)
add_library(licd::eval ALIAS licd_eval)
target_include_directories(licd_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(licd_eval PUBLIC licd::toolkit licd::core PRIVATE yaml-cpp)
licd_set_warnings(licd_eval)

# Debian's python3-matplotlib belongs to /usr/bin/python3; prefer it over other interpreters.
# Cached, so that tests/eval sees the same interpreter.
find_program(LICD_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT LICD_PYTHON3)
  set(LICD_PYTHON3 python3 CACHE FILEPATH "Python interpreter with matplotlib for lic-eval" FORCE)
endif()

add_executable(lic-eval main.cpp)
target_link_libraries(lic-eval PRIVATE licd::eval licd::version CLI11::CLI11)
target_compile_definitions(lic-eval PRIVATE
  LICD_EVAL_PYTHON="${LICD_PYTHON3}"
  LICD_EVAL_INSTALLED_PLOT_SCRIPT="${CMAKE_INSTALL_FULL_DATADIR}/licd/plot_eval.py")
licd_set_warnings(lic-eval)
# The plotting script sits beside the executable in the build tree, where lic-eval looks first.
configure_file(plot_eval.py ${CMAKE_CURRENT_BINARY_DIR}/plot_eval.py COPYONLY)

install(TARGETS lic-eval RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS plot_eval.py DESTINATION ${CMAKE_INSTALL_DATADIR}/licd)
