// libFuzzer driver (preset `fuzz`); docs/store.md gives the commands.
#include "input_fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return cdemo::input_fuzz::cli_import(data, size);
}
