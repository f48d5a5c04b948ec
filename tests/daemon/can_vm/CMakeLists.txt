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
# A real-time replay in a guest. Beside ctest -j 2 (or two CPU hogs) it had failed with the
# LiDAR bit missing for 0.4-1.9 s (in the two reproduced runs from pose time 1003.9 on): the
# scan at 1003.0, the first with a full window, inserted 8 SLAM planes through rows x rows
# innovation solves (55.6 ms natively) and the starved guest's estimator fell more than the 1 s
# contribution window behind. Tall updates are compressed now (17.6 ms); beside two hogs 5 of 5
# runs pass (before 0 of 2).
set_tests_properties(daemon_can_vm_socketcan PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 LABELS "hil;can_vm")
