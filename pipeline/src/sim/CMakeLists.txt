# SIMULATION ONLY: the built-in simulated house (issue 4). See docs/simulator.md.
divnav_library(divnav_sim
  SOURCES sim_random.cpp vocabulary.cpp scene.cpp scene_generator.cpp sim_camera.cpp agent.cpp
    renderer.cpp sim_image_export.cpp embedding_space.cpp sim_vision_language_encoder.cpp
    scene_relations.cpp sim_detector.cpp sim_validator.cpp episode.cpp
  PUBLIC_DEPS divnav_core
  PRIVATE_DEPS ${OpenCV_LIBS} nlohmann_json::nlohmann_json spdlog::spdlog)
