licd_add_test(test_lidar_frontend SOURCES test_deskew.cpp test_planar_points.cpp test_lidar_options.cpp LIBS licd::core)
licd_add_test(test_lidar_planes SOURCES test_plane_geometry.cpp test_plane_tracker.cpp test_lidar_updater.cpp test_corridor_planes.cpp LIBS licd::core)
