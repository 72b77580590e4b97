// The fuzz entry points in the normal (gcc) build: the seed corpus, then a generated
// corpus of mutated valid samples and random bytes, all seeded. A crash or an abort()
// of an invariant fails the test. Long libFuzzer runs: docs/store.md.
#include <cdemo/msg/cdemoPubSubTypes.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include "cdemo/core/free_space.hpp"
#include "cdemo/dds/convert.hpp"
#include "cdemo/formats/json_formats.hpp"
#include "fuzz_targets.hpp"

namespace cdemo::store_fuzz {
namespace {

std::vector<std::uint8_t> serialize(const msg::CorrectionSubmit& sample) {
  msg::CorrectionSubmitPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(
      type.getSerializedSizeProvider(const_cast<msg::CorrectionSubmit*>(&sample))());
  EXPECT_TRUE(type.serialize(const_cast<msg::CorrectionSubmit*>(&sample), &payload));
  return {payload.data, payload.data + payload.length};
}

std::vector<std::uint8_t> valid_submit(std::mt19937_64& rng) {
  core::DecisionConfig config;
  auto state = core::make_open_state(config, 0.2F, 2.0F);
  std::uniform_real_distribution<float> d(0.0F, 4.0F);
  for (auto& x : state.slot_dist) x = d(rng);
  msg::CorrectionSubmit s;
  s.client_id(1);
  s.request_id(rng() | 1);
  s.op(msg::OP_ADD);
  s.point(rng() % 2 == 0 ? msg::DECISION_ACTION : msg::DECISION_DRIBBLE_DIRECTION);
  s.state(dds::to_msg(state));
  s.choice(dds::to_msg(core::Choice{core::Action::kDribble, static_cast<int>(rng() % 15)}));
  s.teacher_id("fuzz");
  return serialize(s);
}

void mutate(std::vector<std::uint8_t>& bytes, std::mt19937_64& rng) {
  const int edits = 1 + static_cast<int>(rng() % 8);
  for (int e = 0; e < edits && !bytes.empty(); ++e) {
    const auto at = rng() % bytes.size();
    switch (rng() % 4) {
      case 0:
        bytes[at] = static_cast<std::uint8_t>(rng());
        break;
      case 1:
        bytes[at] ^= static_cast<std::uint8_t>(1U << (rng() % 8));
        break;
      case 2:
        bytes.resize(at);
        break;
      default:
        bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(at),
                     static_cast<std::uint8_t>(rng()));
        break;
    }
  }
}

struct Seed {
  std::string name;
  std::vector<std::uint8_t> bytes;
};

std::vector<Seed> seed_corpus(const std::string& kind) {
  std::vector<Seed> out;
  const std::filesystem::path dir = std::filesystem::path(STORE_FUZZ_CORPUS) / kind;
  if (!std::filesystem::exists(dir)) return out;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(entry.path(), std::ios::binary);
    out.push_back({entry.path().filename().string(),
                   {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()}});
  }
  return out;
}

// Regular files in the corpus folder, counted apart from seed_corpus().
std::size_t files_in(const std::string& kind) {
  std::size_t n = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::filesystem::path(STORE_FUZZ_CORPUS) / kind)) {
    n += entry.is_regular_file() ? 1 : 0;
  }
  return n;
}

// What each submit seed does to the scratch store (correction 1, a dribble at the
// action point, at revision 1; make_seeds.cpp writes the seed_* ones). The adds and a
// revert to the current revision commit; the changes are refused by the store (the
// same choice again, a stale target_revision 2, a revert to the future); the damaged
// samples do not decode. A seed not listed here fails the test: say what it is.
const std::map<std::string, SubmitResult>& expected_results() {
  static const std::map<std::string, SubmitResult> results = {
      {"seed_add_action.bin", SubmitResult::kCommitted},
      {"seed_add_dribble.bin", SubmitResult::kCommitted},
      {"revert_to_current.bin", SubmitResult::kCommitted},
      {"seed_supersede.bin", SubmitResult::kRejected},
      {"seed_retract.bin", SubmitResult::kRejected},
      {"seed_revert.bin", SubmitResult::kRejected},
      {"header_only.bin", SubmitResult::kNotDecoded},
      {"huge_sequence.bin", SubmitResult::kNotDecoded},
  };
  return results;
}

TEST(StoreFuzzReplay, SubmitSamplesNeverCrashTheStore) {
  std::mt19937_64 rng(1234);
  const auto seeds = seed_corpus("submit");
  ASSERT_GT(seeds.size(), 0U) << "no submit seeds in " << STORE_FUZZ_CORPUS;
  EXPECT_EQ(seeds.size(), files_in("submit"));
  for (const auto& seed : seeds) {
    const auto result = replay_submit(seed.bytes.data(), seed.bytes.size());
    const auto expected = expected_results().find(seed.name);
    if (expected == expected_results().end()) {
      ADD_FAILURE() << seed.name << ": a seed of unknown kind (" << to_string(result) << ")";
      continue;
    }
    EXPECT_EQ(result, expected->second)
        << seed.name << ": " << to_string(result) << ", expected " << to_string(expected->second);
  }
  std::map<SubmitResult, int> mutated;
  for (int i = 0; i < 6000; ++i) {
    auto bytes = valid_submit(rng);
    if (i % 10 != 0) {
      mutate(bytes, rng);
      ++mutated[replay_submit(bytes.data(), bytes.size())];
    } else {  // every tenth one stays valid, and is committed
      EXPECT_EQ(replay_submit(bytes.data(), bytes.size()), SubmitResult::kCommitted) << i;
    }
  }
  // The mutations reach each stage: decoding, conversion or validation, the commit.
  std::string counts;
  for (const auto& [result, n] : mutated)
    counts += std::string(to_string(result)) + ": " + std::to_string(n) + "; ";
  EXPECT_GT(mutated[SubmitResult::kNotDecoded], 0) << counts;
  EXPECT_GT(mutated[SubmitResult::kNotConverted] + mutated[SubmitResult::kInvalid], 0) << counts;
  EXPECT_GT(mutated[SubmitResult::kCommitted], 0) << counts;
  if (::testing::Test::HasFailure()) std::cerr << "mutated samples: " << counts << '\n';
  for (int i = 0; i < 2000; ++i) {
    std::vector<std::uint8_t> noise(rng() % 300);
    for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
    // Random bytes are never a valid change.
    EXPECT_NE(replay_submit(noise.data(), noise.size()), SubmitResult::kCommitted) << i;
  }
}

TEST(StoreFuzzReplay, ImportTextNeverCrashes) {
  std::mt19937_64 rng(99);
  core::DecisionConfig config;
  formats::CorrectionsFile file;
  for (std::uint64_t id = 1; id <= 3; ++id) {
    core::Correction c;
    c.id = id;
    c.state = core::make_open_state(config, 0.1F, 2.0F);
    file.corrections.push_back(c);
  }
  const std::string valid = formats::corrections_to_text(file);
  const auto seeds = seed_corpus("import");
  ASSERT_GT(seeds.size(), 0U) << "no import seeds in " << STORE_FUZZ_CORPUS;
  EXPECT_EQ(seeds.size(), files_in("import"));
  for (const auto& seed : seeds) {
    const int found = replay_import(seed.bytes.data(), seed.bytes.size());
    if (seed.name == "seed_three.json") {
      EXPECT_EQ(found, 3) << seed.name;
    }
  }
  int parsed = 0;
  for (int i = 0; i < 3000; ++i) {
    std::vector<std::uint8_t> bytes(valid.begin(), valid.end());
    if (i > 0) mutate(bytes, rng);
    const int found = replay_import(bytes.data(), bytes.size());
    if (i == 0) {
      EXPECT_EQ(found, 3);
    }
    parsed += found >= 0 ? 1 : 0;
  }
  EXPECT_GT(parsed, 1);     // some mutated texts still parse (and so were validated)
  EXPECT_LT(parsed, 3000);  // and some do not
}

}  // namespace
}  // namespace cdemo::store_fuzz
