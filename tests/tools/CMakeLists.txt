licd_add_test(test_groundtruth_io SOURCES test_groundtruth_io.cpp LIBS licd::toolkit)
