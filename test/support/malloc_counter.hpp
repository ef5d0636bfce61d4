#pragma once
/// Counts every malloc-family call of the process while a CountAllocations is alive (glibc's
/// malloc is interposed by malloc_counter.cpp). Link divnav_test_malloc_counter; only in binaries
/// labelled nosan (sanitizers interpose malloc themselves).

namespace divnav::testing {

class CountAllocations {
 public:
  CountAllocations();
  ~CountAllocations();
  CountAllocations(const CountAllocations&) = delete;
  CountAllocations& operator=(const CountAllocations&) = delete;
  long count() const;
};

}  // namespace divnav::testing
