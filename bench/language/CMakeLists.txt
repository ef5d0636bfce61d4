# Speed of the language layer's offline parts: rule-based decomposition, lexicon loading, reply
# parsing, JSON serialisation (the LVLM round trip itself is network- and model-bound).
add_executable(bm_language bm_language.cpp)
target_link_libraries(bm_language PRIVATE divnav_options divnav_language benchmark::benchmark)
target_compile_definitions(bm_language PRIVATE DIVNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
