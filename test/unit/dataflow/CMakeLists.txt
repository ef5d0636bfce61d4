# In-process topics, mailboxes and runners; run under TSan too (label tsan).
divnav_test(test_dataflow
  SOURCES message_pool_test.cpp mailbox_test.cpp topic_test.cpp runners_test.cpp stage_test.cpp
  DEPS divnav_dataflow
  LABELS tsan)
