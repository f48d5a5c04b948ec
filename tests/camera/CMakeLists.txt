# tests/camera
licd_add_test(test_camera_euroc SOURCES test_euroc.cpp LIBS licd::camera_io)
licd_add_test(test_camera_frame_timing SOURCES test_frame_timing.cpp LIBS licd::camera_io)
licd_add_test(test_camera_kalibr SOURCES test_kalibr.cpp LIBS licd::camera_io)
find_package(ZLIB REQUIRED)
licd_add_test(test_camera_image_check SOURCES test_image_check.cpp LIBS licd::camera_io ZLIB::ZLIB)
