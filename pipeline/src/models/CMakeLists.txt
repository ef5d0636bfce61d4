# Model loading (issue 18; docs/perception.md): model cards, image preprocessing, the CLIP BPE
# tokenizer, YOLO raw-head decode + NMS and the OpenCV DNN detector (always built), and the
# TorchScript image / text encoders and detector (only with libtorch, DIVNAV_HAVE_TORCH).
# Files of the encoder part: model_card, image_preprocess, clip_tokenizer, torchscript_encoders,
# model_loader. Files of the detector part: yolo_decode, opencv_yolo_detector,
# torchscript_detector, detector_loader.
# zlib: the CLIP tokenizer reads OpenAI's gzipped merges file.
find_package(ZLIB REQUIRED)
divnav_library(divnav_models
  SOURCES model_card.cpp image_preprocess.cpp clip_tokenizer.cpp model_loader.cpp
          yolo_decode.cpp yolo_classes.cpp yolo_detector_base.cpp opencv_yolo_detector.cpp
          detector_loader.cpp
  # yaml-cpp is public: model_card.hpp keeps the detector's section as a YAML::Node.
  PUBLIC_DEPS divnav_perception yaml-cpp
  PRIVATE_DEPS ${OpenCV_LIBS} spdlog::spdlog ZLIB::ZLIB)
if(DIVNAV_HAVE_TORCH)
  target_sources(divnav_models PRIVATE torchscript_encoders.cpp torchscript_detector.cpp)
  # libtorch's headers are not warning-clean under the project's flags: include them as system.
  target_include_directories(divnav_models SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
  target_link_libraries(divnav_models PRIVATE ${TORCH_LIBRARIES})
  target_compile_definitions(divnav_models PRIVATE DIVNAV_HAVE_TORCH=1)
endif()
