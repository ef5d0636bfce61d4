divnav_test(test_mapping SOURCES rgbd_mapping_job_test.cpp mapper_test.cpp
            DEPS divnav_mapping divnav_test_support)
