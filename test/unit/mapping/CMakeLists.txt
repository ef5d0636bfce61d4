divnav_test(test_mapping SOURCES rgbd_mapping_job_test.cpp mapper_test.cpp
            DEPS divnav_mapping divnav_test_support)
# map-rgbd with model cards (issue 18): tiny TorchScript modules with libtorch; without it, the
# not-built error.
divnav_test(test_mapping_models SOURCES rgbd_mapping_models_test.cpp
            DEPS divnav_mapping divnav_models ${TORCH_LIBRARIES})
if(DIVNAV_HAVE_TORCH)
  target_compile_definitions(test_mapping_models PRIVATE DIVNAV_HAVE_TORCH=1)
endif()
