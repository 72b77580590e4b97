// Writes the valid seeds of the fuzz corpus (docs/store.md, "Fuzzing"): one
// CorrectionSubmit per op and decision point, and a corrections file. Without them
// libFuzzer spends its short CI run rediscovering the CDR layout of a sample.
// Usage: store_fuzz_make_seeds CORPUS_DIR (writes CORPUS_DIR/{submit,import,cli_import,
// dds}/seed_*; the json and yaml seeds are files of docs/examples and scenarios/).
#include <cdemo/msg/cdemoPubSubTypes.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cdemo/core/free_space.hpp"
#include "cdemo/dds/convert.hpp"
#include "cdemo/formats/json_formats.hpp"

namespace {

using cdemo::core::Action;
using cdemo::core::Choice;
using cdemo::core::DecisionPoint;

cdemo::core::ObservedState sample_state(const cdemo::core::DecisionConfig& config,
                                        float goal_angle) {
  auto state = cdemo::core::make_open_state(config, goal_angle, 2.5F);
  // A few near obstacles and a goal flag, so the seed is not one repeated value.
  for (std::size_t i = 0; i < state.slot_dist.size(); i += 3) {
    state.slot_dist[i] = 0.4F + 0.1F * static_cast<float>(i);
  }
  state.goal_flags[state.goal_flags.size() / 2] = 1;
  state.robot_id = 3;
  state.time_ns = 123'456'789;
  return state;
}

void write_file(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

template <typename PubSub>
std::string serialize(typename PubSub::type sample) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  if (!type.serialize(&sample, &payload)) throw std::runtime_error("cannot serialise a seed");
  return std::string(reinterpret_cast<const char*>(payload.data), payload.length);
}

void write_submit(const std::filesystem::path& path, cdemo::msg::CorrectionSubmit sample) {
  write_file(path, serialize<cdemo::msg::CorrectionSubmitPubSubType>(std::move(sample)));
}

// A seed of the dds fuzzer: the type's number (input_fuzz_targets.cpp) then the sample.
template <typename PubSub>
void write_dds(const std::filesystem::path& dir, std::uint8_t which, const char* name,
               typename PubSub::type sample) {
  write_file(dir / (std::string("dds/seed_") + name + ".bin"),
             std::string(1, static_cast<char>(which)) + serialize<PubSub>(std::move(sample)));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR\n", argv[0]);
    return 2;
  }
  try {
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir / "submit");
    for (const char* sub : {"import", "cli_import", "dds"}) {
      std::filesystem::create_directories(dir / sub);
    }
    const cdemo::core::DecisionConfig config;

    cdemo::msg::CorrectionSubmit base;
    base.client_id(7);
    base.request_id(1);
    base.point(cdemo::msg::DECISION_ACTION);
    base.state(cdemo::dds::to_msg(sample_state(config, 0.3F)));
    base.choice(cdemo::dds::to_msg(Choice{Action::kShoot, -1}));
    base.author_robot(3);
    base.teacher_id("teacher");

    auto add = base;
    add.op(cdemo::msg::OP_ADD);
    write_submit(dir / "submit/seed_add_action.bin", add);

    auto dribble = base;
    dribble.op(cdemo::msg::OP_ADD);
    dribble.request_id(2);
    dribble.point(cdemo::msg::DECISION_DRIBBLE_DIRECTION);
    dribble.state(cdemo::dds::to_msg(sample_state(config, 2.0F)));
    dribble.choice(cdemo::dds::to_msg(Choice{Action::kDribble, 4}));
    write_submit(dir / "submit/seed_add_dribble.bin", dribble);

    auto supersede = base;
    supersede.op(cdemo::msg::OP_SUPERSEDE);
    supersede.request_id(3);
    supersede.target_id(1);
    supersede.target_revision(1);
    supersede.choice(cdemo::dds::to_msg(Choice{Action::kDribble, -1}));
    write_submit(dir / "submit/seed_supersede.bin", supersede);

    for (const auto& [op, name] : {std::pair{cdemo::msg::OP_RETRACT, "retract"},
                                   std::pair{cdemo::msg::OP_REVERT, "revert"}}) {
      auto change = base;
      change.op(op);
      change.request_id(4);
      change.target_id(1);
      change.target_revision(2);
      write_submit(dir / (std::string("submit/seed_") + name + ".bin"), change);
    }

    cdemo::formats::CorrectionsFile file;
    file.revision = 5;
    for (std::uint64_t id = 1; id <= 3; ++id) {
      cdemo::core::Correction c;
      c.id = id;
      c.point = id == 2 ? DecisionPoint::kDribbleDirection : DecisionPoint::kAction;
      c.state = sample_state(config, 0.5F * static_cast<float>(id));
      c.choice = id == 2 ? Choice{Action::kDribble, 9} : Choice{Action::kDribble, -1};
      c.author_robot = static_cast<std::uint32_t>(id);
      c.teacher = "teacher";
      c.created_ns = 1'000'000 * static_cast<std::int64_t>(id);
      c.revision = id;
      c.version = static_cast<std::uint32_t>(id);
      c.live = id != 3;
      file.corrections.push_back(c);
    }
    write_file(dir / "import/seed_three.json", cdemo::formats::corrections_to_text(file));
    write_file(dir / "cli_import/seed_three.json", cdemo::formats::corrections_to_text(file));

    namespace msg = cdemo::msg;
    write_dds<msg::CorrectionSubmitPubSubType>(dir, 0, "submit_add", add);
    write_dds<msg::CatchUpRequestPubSubType>(dir, 1, "catch_up_request", {});
    const auto correction = cdemo::dds::to_msg(file.corrections[1]);
    write_dds<msg::CorrectionPubSubType>(dir, 2, "correction", correction);
    msg::CatchUpCorrection catch_up;
    catch_up.version(correction);
    write_dds<msg::CatchUpCorrectionPubSubType>(dir, 3, "catch_up_correction", catch_up);
    write_dds<msg::CorrectionReplyPubSubType>(dir, 4, "reply", {});
    write_dds<msg::StoreStatusPubSubType>(dir, 5, "store_status", {});
    msg::DecisionRequest request;
    request.robot_id(3);
    request.request_id(9);
    request.state(cdemo::dds::to_msg(sample_state(config, 0.3F)));
    request.mode("demo");
    write_dds<msg::DecisionRequestPubSubType>(dir, 6, "decision_request", request);
    write_dds<msg::TeacherFeedbackPubSubType>(dir, 7, "feedback", {});
    write_dds<msg::RobotStatusPubSubType>(dir, 8, "robot_status", {});
    write_dds<msg::WorldTruthPubSubType>(dir, 9, "world_truth", {});
    write_dds<msg::TrialResultPubSubType>(dir, 10, "trial_result", {});
    write_dds<msg::ObservedStatePubSubType>(dir, 11, "state",
                                            cdemo::dds::to_msg(sample_state(config, 0.3F)));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "store_fuzz_make_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
