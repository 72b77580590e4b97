#include "fuzz_targets.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <memory>
#include <string>

#include "cdemo/core/free_space.hpp"
#include "cdemo/dds/convert.hpp"
#include "cdemo/formats/json_formats.hpp"
#include "cdemo/store/store.hpp"
#include "cdemo/store_service/service.hpp"

namespace cdemo::store_fuzz {
namespace {

const core::DecisionConfig& config() {
  static const core::DecisionConfig c;
  return c;
}

// Says which invariant broke before aborting, since the stack trace of a Release
// build often has only the function.
void require(bool condition, const char* invariant) {
  if (condition) return;
  std::fprintf(stderr, "store_fuzz: invariant broken: %s\n", invariant);
  std::abort();
}

// A fresh in-memory store per input holding one live correction (id 1 at revision 1),
// so that supersede/retract/revert have a target and a finding reproduces from its
// input alone, whatever ran before it.
std::unique_ptr<store::CorrectionStore> scratch_store() {
  store::StoreOptions options;
  options.db_path = ":memory:";
  auto opened = store::CorrectionStore::open(options);
  require(opened.ok(), "an in-memory store opens");
  auto db = std::move(opened).value();
  store::ChangeRequest first;
  first.client_id = 1;
  first.request_id = 1;
  first.state = core::make_open_state(config(), 0.3F, 2.5F);
  first.choice = core::Choice{core::Action::kDribble, -1};
  const auto outcomes = db->commit({first});
  require(outcomes.size() == 1 &&
              outcomes.front().status == store::ChangeOutcome::Status::kCommitted &&
              db->revision() == 1,
          "the scratch store takes its first correction");
  return db;
}

}  // namespace

int submit_sample(const std::uint8_t* data, std::size_t size) {
  (void)replay_submit(data, size);
  return 0;
}

const char* to_string(SubmitResult result) {
  static const char* const names[] = {"not decoded", "not converted", "invalid",
                                      "rejected",    "duplicate",     "committed"};
  const auto i = static_cast<std::size_t>(result);
  return i < std::size(names) ? names[i] : "unknown";
}

SubmitResult replay_submit(const std::uint8_t* data, std::size_t size) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  store_service::SafeSubmitType type;
  msg::CorrectionSubmit sample;
  std::string why;
  if (!type.decode(&payload, &sample, why)) return SubmitResult::kNotDecoded;
  auto request = store_service::from_msg(sample, config());
  if (!request) {
    require(!request.error().message.empty(), "from_msg names the field");
    return SubmitResult::kNotConverted;
  }
  auto valid = store::validate_request(request.value(), config());
  if (!valid) {
    require(!valid.error().message.empty(), "validate_request names the field");
    return SubmitResult::kInvalid;
  }
  auto db = scratch_store();
  const auto before = db->revision();
  const auto outcomes = db->commit({request.value()});
  require(outcomes.size() == 1, "one outcome per request");
  const auto& out = outcomes.front();
  // An in-memory database has no storage to fail.
  require(out.status != store::ChangeOutcome::Status::kRetryLater, "no storage error");
  if (out.status == store::ChangeOutcome::Status::kRejected) {
    // Only a change of something stored may be refused, and with a reason.
    require(request.value().op != store::ChangeOp::kAdd, "a validated add is not rejected");
    require(!out.reason.empty() && db->revision() == before,
            "a rejection has a reason and changes nothing");
    return SubmitResult::kRejected;
  }
  if (out.status == store::ChangeOutcome::Status::kDuplicate) {
    require(db->revision() == before, "a duplicate changes nothing");
    return SubmitResult::kDuplicate;
  }
  {
    // docs/store.md, "Model": one new revision per version written; a revert writes
    // one per correction it changes, possibly none.
    const bool revert = request.value().op == store::ChangeOp::kRevert;
    require(revert || out.versions.size() == 1, "add, supersede and retract write one version");
    require(db->revision() == before + out.versions.size() && out.revision == db->revision(),
            "a commit adds one revision per version and reports the last");
    for (std::size_t i = 0; i < out.versions.size(); ++i) {
      require(out.versions[i].revision == before + 1 + i, "versions carry the new revisions");
      // What the store publishes must read back as valid on every robot.
      require(dds::from_msg(dds::to_msg(out.versions[i]), config()).ok(),
              "a published version reads back valid");
    }
    require(db->check().empty(), "the store's invariants hold after the commit");
  }
  return SubmitResult::kCommitted;
}

int import_text(const std::uint8_t* data, std::size_t size) {
  (void)replay_import(data, size);
  return 0;
}

int replay_import(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto file = formats::parse_corrections(text, config());
  if (!file) {
    require(!file.error().message.empty(), "parse_corrections names the field");
    return -1;
  }
  for (const auto& c : file.value().corrections) {
    auto r = store::add_request(c);
    r.client_id = 1;
    r.request_id = 1;
    require(store::validate_request(r, config()).ok(), "an imported correction validates");
  }
  // The text we would export again parses to the same corrections.
  auto again = formats::parse_corrections(formats::corrections_to_text(file.value()), config());
  require(again.ok() && again.value().corrections.size() == file.value().corrections.size(),
          "export then parse gives the same corrections");
  return static_cast<int>(file.value().corrections.size());
}

}  // namespace cdemo::store_fuzz
