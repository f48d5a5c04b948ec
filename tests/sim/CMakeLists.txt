# tests/sim
licd_add_test(test_sim_geometry SOURCES test_geometry.cpp LIBS licd::sim)
licd_add_test(test_sim_spline SOURCES test_spline.cpp LIBS licd::sim)
licd_add_test(test_sim_imu SOURCES test_imu.cpp LIBS licd::sim)
licd_add_test(test_sim_lidar SOURCES test_lidar.cpp LIBS licd::sim licd::vlp16)
licd_add_test(test_sim_camera SOURCES test_camera.cpp LIBS licd::sim)
licd_add_test(test_sim_recording SOURCES test_recording.cpp
              LIBS licd::sim licd::recording licd::xsens licd::vlp16 licd::driver_common licd::eval)
licd_add_test(test_sim_live SOURCES test_live.cpp LIBS licd::sim licd::xsens licd::vlp16)
licd_add_test(test_sim_real_imu SOURCES test_real_imu.cpp LIBS licd::sim licd::recording licd::xsens)
licd_add_test(test_sim_faults SOURCES test_faults.cpp LIBS licd::sim licd::recording licd::xsens licd::vlp16)
