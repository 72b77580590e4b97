#include "fuzz_targets.hpp"

#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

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

store::CorrectionStore& scratch_store() {
  static std::unique_ptr<store::CorrectionStore> s = [] {
    store::StoreOptions options;
    options.db_path = ":memory:";
    auto opened = store::CorrectionStore::open(options);
    if (!opened) std::abort();
    return std::move(opened).value();
  }();
  return *s;
}

void require(bool condition) {
  if (!condition) std::abort();
}

}  // namespace

int submit_sample(const std::uint8_t* data, std::size_t size) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  store_service::SafeSubmitType type;
  msg::CorrectionSubmit sample;
  if (!type.deserialize(&payload, &sample)) return 0;
  auto request = store_service::from_msg(sample);
  if (!request) {
    require(!request.error().message.empty());
    return 0;
  }
  auto valid = store::validate_request(request.value(), config());
  if (!valid) {
    require(!valid.error().message.empty());
    return 0;
  }
  if (request.value().op != store::ChangeOp::kAdd) return 0;
  auto& db = scratch_store();
  const auto before = db.revision();
  const auto outcomes = db.commit({request.value()});
  require(outcomes.size() == 1);
  const auto& out = outcomes.front();
  require(out.status != store::ChangeOutcome::Status::kRejected);
  if (out.status == store::ChangeOutcome::Status::kCommitted) {
    require(db.revision() == before + 1 && out.revision == db.revision());
    // What the store publishes must read back as valid on every robot.
    require(dds::from_msg(dds::to_msg(out.versions.front()), config()).ok());
  }
  return 0;
}

int import_text(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto file = formats::parse_corrections(text, config());
  if (!file) {
    require(!file.error().message.empty());
    return 0;
  }
  for (const auto& c : file.value().corrections) {
    store::ChangeRequest r;
    r.client_id = 1;
    r.request_id = 1;
    r.point = c.point;
    r.state = c.state;
    r.choice = c.choice;
    r.author_robot = c.author_robot;
    r.teacher = c.teacher;
    require(store::validate_request(r, config()).ok());
  }
  // The text we would export again parses to the same corrections.
  auto again = formats::parse_corrections(formats::corrections_to_text(file.value()), config());
  require(again.ok() && again.value().corrections.size() == file.value().corrections.size());
  return 0;
}

}  // namespace cdemo::store_fuzz
