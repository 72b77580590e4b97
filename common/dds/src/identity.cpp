#include "cdemo/dds/identity.hpp"

#include <random>

namespace cdemo::dds {

namespace {

// random_device, not a clock-seeded engine: two processes started in the same
// microsecond (a launcher, containers) must not draw the same value.
std::uint64_t random_u64() {
  std::random_device device;
  return (static_cast<std::uint64_t>(device()) << 32U) ^ static_cast<std::uint64_t>(device());
}

}  // namespace

std::uint64_t random_incarnation() {
  for (;;) {
    if (const auto value = random_u64(); value != 0) return value;
  }
}

std::uint32_t random_client_id() {
  for (;;) {
    if (const auto value = static_cast<std::uint32_t>(random_u64()); value != 0) return value;
  }
}

}  // namespace cdemo::dds
