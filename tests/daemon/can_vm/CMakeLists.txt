# SocketCAN hardware-in-the-loop (issue 6) in a user-mode Linux guest: run_can_vm.sh.
# The shim is LD_PRELOADed into linux.uml, so it stays uninstrumented (no fuzz build).
if(LICD_BUILD_FUZZERS OR NOT TARGET lic-sim)
  return()
endif()
add_library(licd_uml_fpregs_shim MODULE uml_fpregs_shim.cpp)
target_link_libraries(licd_uml_fpregs_shim PRIVATE ${CMAKE_DL_LIBS})
licd_set_warnings(licd_uml_fpregs_shim)

add_test(NAME daemon_can_vm_socketcan
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_can_vm.sh $<TARGET_FILE:licd> $<TARGET_FILE:lic-sim>
                 $<TARGET_FILE:licd_uml_fpregs_shim> ${PROJECT_SOURCE_DIR}/config/licd.dbc)
# Alone: a real-time replay in a guest. Beside the heavy tests of ctest -j 2 it failed once with
# the LiDAR bit missing from 22 cycles (0.44 s) while all 58 LiDAR updates were made, i.e. the
# estimator thread ran more than the 1 s contribution window behind the IMU poses; alone it
# passes (5 of 5 reruns).
set_tests_properties(daemon_can_vm_socketcan PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 RUN_SERIAL TRUE
                     LABELS "hil;can_vm")
