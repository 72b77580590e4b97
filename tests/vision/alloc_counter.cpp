#include "alloc_counter.hpp"

#include <cstdlib>
#include <new>

namespace cdemo::vision::test_alloc {

std::size_t& counter() {
  thread_local std::size_t count = 0;
  return count;
}

bool& counting() {
  thread_local bool on = false;
  return on;
}

}  // namespace cdemo::vision::test_alloc

void* operator new(std::size_t size) {
  if (cdemo::vision::test_alloc::counting()) ++cdemo::vision::test_alloc::counter();
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}

void* operator new[](std::size_t size) { return operator new(size); }

void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
