# tests/bags: ROS 1 bags (python3-rosbag), MCAP (npm @mcap/core) and rosbag2 files written by
# the reference implementations in the test, read by licd_bag / BagSource.
licd_add_test(test_bag_ros1 SOURCES test_ros1_bag.cpp LIBS licd::recording licd::bag licd::vlp16 yaml-cpp)
target_include_directories(test_bag_ros1 PRIVATE ${PROJECT_SOURCE_DIR}/tests/recording)
licd_add_test(test_bag_mcap SOURCES test_mcap.cpp LIBS licd::recording licd::bag yaml-cpp)
target_include_directories(test_bag_mcap PRIVATE ${PROJECT_SOURCE_DIR}/tests/recording)
licd_add_test(test_bag_rosbag2 SOURCES test_rosbag2.cpp LIBS licd::recording licd::bag yaml-cpp)
target_include_directories(test_bag_rosbag2 PRIVATE ${PROJECT_SOURCE_DIR}/tests/recording)
licd_add_test(test_bag_euroc SOURCES test_bag_euroc.cpp LIBS licd::recording licd::bag licd::camera_io yaml-cpp)
target_include_directories(test_bag_euroc PRIVATE ${PROJECT_SOURCE_DIR}/tests/recording)
