// Replays the input fuzzers' corpora (tests/corrections_store/fuzz_corpus/{json,yaml,dds,
// cli_import}: seeds and every finding) through the fuzz entry points in the normal
// build, so a finding that was fixed stays fixed (docs/store.md, "Fuzzing"). A broken
// invariant aborts the test; a crash fails it.
#include <cdemo/msg/cdemoPubSubTypes.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "cdemo/dds/participant.hpp"
#include "input_fuzz_targets.hpp"

namespace cdemo::input_fuzz {
namespace {

std::vector<std::uint8_t> bytes_of(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Runs every regular file of the corpus folder through `target`, which must return 0
// and throw nothing (a broken invariant inside aborts the process, failing the test);
// returns how many it ran. Each corpus holds its seeds and findings: fewer than
// the files it held when these tests were written means the folder is not what it
// should be (issue 26: the tests asserted only that it was not empty).

std::size_t replay(const std::string& folder, int (*target)(const std::uint8_t*, std::size_t)) {
  std::size_t count = 0;
  std::size_t files = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::filesystem::path(INPUT_FUZZ_CORPUS) / folder)) {
    if (!entry.is_regular_file()) continue;
    ++files;
    const auto data = bytes_of(entry.path());
    SCOPED_TRACE(entry.path().string());
    int result = -1;
    EXPECT_NO_THROW(result = target(data.data(), data.size()));
    EXPECT_EQ(result, 0);
    ++count;
  }
  EXPECT_EQ(count, files);
  return count;
}

TEST(InputFuzzReplay, JsonCorpus) { EXPECT_GE(replay("json", json_readers), 5U); }
TEST(InputFuzzReplay, YamlCorpus) { EXPECT_GE(replay("yaml", yaml_readers), 7U); }
TEST(InputFuzzReplay, DdsCorpus) { EXPECT_GE(replay("dds", dds_samples), 12U); }
TEST(InputFuzzReplay, CliImportCorpus) { EXPECT_GE(replay("cli_import", cli_import), 2U); }

// A boolean byte other than 0/1 makes Fast CDR throw out of the generated type's
// deserialize(); only the store's readers caught it, so one such sample ended a robot or
// the teacher station. Every Participant topic now uses dds::SafePubSubType.
std::vector<std::uint8_t> serialized(const cdemo::msg::DecisionRequest& request) {
  cdemo::msg::DecisionRequestPubSubType type;
  auto sample = request;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  EXPECT_TRUE(type.serialize(&sample, &payload));
  return {payload.data, payload.data + payload.length};
}

TEST(InputFuzzReplay, ABadBooleanByteIsNotASampleInsteadOfAnException) {
  cdemo::msg::DecisionRequest request;
  request.has_match(false);
  auto bytes = serialized(request);
  request.has_match(true);
  const auto with_match = serialized(request);
  ASSERT_EQ(bytes.size(), with_match.size());
  const auto at = std::mismatch(bytes.begin(), bytes.end(), with_match.begin()).first;
  ASSERT_NE(at, bytes.end()) << "has_match is not on the wire?";
  *at = 0x07;  // the boolean has_match, neither 0 nor 1
  eprosima::fastrtps::rtps::SerializedPayload_t bad(static_cast<std::uint32_t>(bytes.size()));
  std::copy(bytes.begin(), bytes.end(), bad.data);
  bad.length = static_cast<std::uint32_t>(bytes.size());
  cdemo::msg::DecisionRequest decoded;
  cdemo::msg::DecisionRequestPubSubType plain;
  EXPECT_ANY_THROW((void)plain.deserialize(&bad, &decoded)) << "Fast CDR no longer throws?";
  bad.pos = 0;
  cdemo::dds::SafePubSubType<cdemo::msg::DecisionRequestPubSubType> safe;
  std::string why;
  EXPECT_FALSE(safe.decode(&bad, &decoded, why));
  EXPECT_FALSE(why.empty());
  bytes.insert(bytes.begin(), 6);  // dds_samples: type 6 is DecisionRequest
  EXPECT_EQ(dds_samples(bytes.data(), bytes.size()), 0);
}

}  // namespace
}  // namespace cdemo::input_fuzz
