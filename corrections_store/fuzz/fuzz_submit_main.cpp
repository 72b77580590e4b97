// libFuzzer driver (preset `fuzz`); docs/store.md gives the commands.
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return cdemo::store_fuzz::submit_sample(data, size);
}
