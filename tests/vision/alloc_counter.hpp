#pragma once

#include <cstddef>

// Counts heap allocations made by this thread while a CountAllocations is alive, so that
// tests can check the per-frame paths do not allocate. alloc_counter.cpp replaces the
// global operator new of the test binary.
namespace cdemo::vision::test_alloc {

std::size_t& counter();
bool& counting();

class CountAllocations {
 public:
  CountAllocations() {
    counter() = 0;
    counting() = true;
  }
  ~CountAllocations() { counting() = false; }
  CountAllocations(const CountAllocations&) = delete;
  CountAllocations& operator=(const CountAllocations&) = delete;
  [[nodiscard]] std::size_t count() const { return counter(); }
};

}  // namespace cdemo::vision::test_alloc
