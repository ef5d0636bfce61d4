// Default ThreadSanitizer suppressions for tests that run Cyclone DDS: libddsc is not built with
// TSan, so its internal synchronisation is invisible and its intercepted calls (recvmsg, memcpy)
// show up as races among Cyclone's own threads. Our code is still checked: the hand-off from the
// listener to the worker goes through instrumented atomics (TripleBuffer).
extern "C" const char* __tsan_default_suppressions();
extern "C" const char* __tsan_default_suppressions() {
  return "called_from_lib:libddsc.so.0debian\n"
         "race:libddsc.so.0debian\n";
}
