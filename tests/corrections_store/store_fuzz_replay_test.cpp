// The fuzz entry points in the normal (gcc) build: the seed corpus, then a generated
// corpus of mutated valid samples and random bytes, all seeded. A crash or an abort()
// of an invariant fails the test. Long libFuzzer runs: docs/store.md.
#include <cdemo/msg/cdemoPubSubTypes.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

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

std::vector<std::vector<std::uint8_t>> seed_corpus(const std::string& kind) {
  std::vector<std::vector<std::uint8_t>> out;
  const std::filesystem::path dir = std::filesystem::path(STORE_FUZZ_CORPUS) / kind;
  if (!std::filesystem::exists(dir)) return out;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(entry.path(), std::ios::binary);
    out.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return out;
}

TEST(StoreFuzzReplay, SubmitSamplesNeverCrashTheStore) {
  std::mt19937_64 rng(1234);
  int runs = 0;
  for (const auto& input : seed_corpus("submit")) {
    EXPECT_EQ(submit_sample(input.data(), input.size()), 0);
    ++runs;
  }
  for (int i = 0; i < 6000; ++i, ++runs) {
    auto bytes = valid_submit(rng);
    if (i % 10 != 0) mutate(bytes, rng);  // every tenth one stays valid
    EXPECT_EQ(submit_sample(bytes.data(), bytes.size()), 0);
  }
  for (int i = 0; i < 2000; ++i, ++runs) {
    std::vector<std::uint8_t> noise(rng() % 300);
    for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
    EXPECT_EQ(submit_sample(noise.data(), noise.size()), 0);
  }
  EXPECT_GE(runs, 8000);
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
  for (const auto& input : seed_corpus("import")) {
    EXPECT_EQ(import_text(input.data(), input.size()), 0);
  }
  for (int i = 0; i < 3000; ++i) {
    std::vector<std::uint8_t> bytes(valid.begin(), valid.end());
    if (i > 0) mutate(bytes, rng);
    EXPECT_EQ(import_text(bytes.data(), bytes.size()), 0);
  }
}

}  // namespace
}  // namespace cdemo::store_fuzz
