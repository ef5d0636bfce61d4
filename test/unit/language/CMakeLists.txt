# Rule-based decomposer, lexicon, sanitiser: pure functions, also run under TSan.
divnav_test(test_language
  SOURCES rule_decomposer_test.cpp lexicon_test.cpp decomposition_json_test.cpp
    decomposition_test.cpp relation_decomposition_test.cpp demand_phrasings_test.cpp
  DEPS divnav_language
  LABELS tsan)
# LVLM client, decomposer and validator against a scripted cpp-httplib server on 127.0.0.1.
# Debian's cpp-httplib is a compiled library whose ABI depends on the defines in its .pc file.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
divnav_test(test_language_lvlm
  SOURCES lvlm_client_test.cpp lvlm_decomposer_test.cpp lvlm_validator_test.cpp
  DEPS divnav_language PkgConfig::CPP_HTTPLIB ${OpenCV_LIBS}
  LABELS unit)
# The real llama-server test (skipped unless DIVNAV_LLAMA_SERVER and DIVNAV_LLAMA_MODEL are set;
# deploy/llama-server-test.sh builds the server and the model and runs it).
divnav_test(test_language_llama
  SOURCES llama_server_test.cpp
  DEPS divnav_language PkgConfig::CPP_HTTPLIB
  LABELS unit)
