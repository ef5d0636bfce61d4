# Tests of pipeline/src/models (issue 18). The TorchScript tests build only with libtorch.
divnav_test(test_models_card SOURCES model_card_test.cpp image_preprocess_test.cpp DEPS divnav_models)
divnav_test(test_clip_tokenizer SOURCES clip_tokenizer_test.cpp DEPS divnav_models)
divnav_test(test_yolo_decode SOURCES yolo_decode_test.cpp DEPS divnav_models)
divnav_test(test_yolo_decode_allocation SOURCES yolo_decode_allocation_test.cpp
            DEPS divnav_models divnav_test_malloc_counter LABELS nosan)
# Runs make_yolo_onnx.py (/usr/bin/python3 + python3-onnx) into a temp folder at test time; uses
# cv::dnn directly once to check the graphs.
divnav_test(test_opencv_yolo_detector SOURCES opencv_yolo_detector_test.cpp
            DEPS divnav_models ${OpenCV_LIBS})
if(DIVNAV_HAVE_TORCH)
  divnav_test(test_torchscript_encoders SOURCES torchscript_encoders_test.cpp
              DEPS divnav_models ${TORCH_LIBRARIES})
  divnav_test(test_torchscript_detector SOURCES torchscript_detector_test.cpp
              DEPS divnav_models ${TORCH_LIBRARIES})
else()
  divnav_test(test_models_without_torch SOURCES without_torch_test.cpp DEPS divnav_models)
endif()
