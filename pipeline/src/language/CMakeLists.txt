# divnav_language: instruction decomposition (rule-based and LVLM) and LVLM validation.
divnav_library(divnav_language
  SOURCES
    instruction_sanitizer.cpp lexicon.cpp rule_decomposer.cpp decomposition.cpp
    decomposition_json.cpp
    http_client.cpp circuit_breaker.cpp lvlm_client.cpp prompt_template.cpp lvlm_decomposer.cpp
    lvlm_validator.cpp
  PUBLIC_DEPS divnav_core nlohmann_json::nlohmann_json
  PRIVATE_DEPS yaml-cpp spdlog::spdlog CURL::libcurl ${OpenCV_LIBS})
# Where the data files (lexicon, prompt templates, schemas) are found when nothing else is said.
target_compile_definitions(divnav_language PRIVATE
  DIVNAV_LANGUAGE_DATA_DIR="${PROJECT_SOURCE_DIR}/deploy/language")
