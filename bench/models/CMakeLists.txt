# Speed of the model backends (issue 18; docs/perception.md, "Measured times"). The models are
# made by the scripts beside this file into an ignored build folder.
add_executable(bm_detector bm_detector.cpp)
target_link_libraries(bm_detector PRIVATE divnav_options divnav_models benchmark::benchmark)
# The TorchScript image and text encoders (make_encoders.py makes the models).
add_executable(bm_encoders bm_encoders.cpp)
target_link_libraries(bm_encoders PRIVATE divnav_options divnav_models benchmark::benchmark)
