divnav_test(test_language
  SOURCES rule_decomposer_test.cpp lexicon_test.cpp
  DEPS divnav_language
  LABELS unit tsan)
