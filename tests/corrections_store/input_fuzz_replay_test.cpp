// Replays the input fuzzers' corpora (tests/corrections_store/fuzz_corpus/{json,yaml,dds,
// cli_import}: seeds and every finding) through the fuzz entry points in the normal
// build, so a finding that was fixed stays fixed (docs/store.md, "Fuzzing"). A broken
// invariant aborts the test; a crash fails it.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "input_fuzz_targets.hpp"

namespace cdemo::input_fuzz {
namespace {

std::vector<std::uint8_t> bytes_of(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Runs every file of the corpus folder through `target`; returns how many it ran.
std::size_t replay(const std::string& folder, int (*target)(const std::uint8_t*, std::size_t)) {
  std::size_t count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(
           std::filesystem::path(INPUT_FUZZ_CORPUS) / folder)) {
    const auto data = bytes_of(entry.path());
    SCOPED_TRACE(entry.path().string());
    target(data.data(), data.size());
    ++count;
  }
  return count;
}

TEST(InputFuzzReplay, JsonCorpus) { EXPECT_GT(replay("json", json_readers), 0U); }
TEST(InputFuzzReplay, YamlCorpus) { EXPECT_GT(replay("yaml", yaml_readers), 0U); }
TEST(InputFuzzReplay, DdsCorpus) { EXPECT_GT(replay("dds", dds_samples), 0U); }
TEST(InputFuzzReplay, CliImportCorpus) { EXPECT_GT(replay("cli_import", cli_import), 0U); }

// A boolean byte other than 0/1 made Fast CDR throw out of every program's readers but
// the store's (found by store_fuzz_dds): decoded now as "not a sample", for every type.
TEST(InputFuzzReplay, ABadBooleanByteIsNotASampleForAnyType) {
  for (std::uint8_t type = 0; type < kSampleTypes; ++type) {
    std::vector<std::uint8_t> sample(512, 0x07);
    sample[0] = type;
    sample[1] = 0x00;
    sample[2] = 0x01;  // CDR little endian
    EXPECT_EQ(dds_samples(sample.data(), sample.size()), 0);
  }
}

}  // namespace
}  // namespace cdemo::input_fuzz
