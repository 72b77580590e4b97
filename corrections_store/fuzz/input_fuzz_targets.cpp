#include "input_fuzz_targets.hpp"

#include <cdemo/msg/cdemoPubSubTypes.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "cdemo/dds/convert.hpp"
#include "cdemo/formats/json_formats.hpp"
#include "cdemo/station_link/views_from_msg.hpp"
#include "cdemo/store/store.hpp"
#include "cdemo/store_service/service.hpp"
#include "input_fuzz_checks.hpp"

namespace cdemo::input_fuzz {
namespace {

// Every correction a reader hands on must be one the store would take.
void require_storable(const std::vector<core::Correction>& corrections) {
  for (const auto& c : corrections) {
    require(c.state.time_ns >= 0 && c.created_ns >= 0, "no 64-bit field is stored negative");
    auto r = store::add_request(c);
    r.client_id = 1;
    r.request_id = 1;
    require(store::validate_request(r, config()).ok(), "a parsed correction validates");
  }
}

template <typename PubSub>
bool decode(const std::uint8_t* data, std::size_t size, typename PubSub::type& sample) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  dds::SafePubSubType<PubSub> type;
  std::string why;
  return type.decode(&payload, &sample, why);
}

template <typename PubSub, typename Convert>
void decode_then(const std::uint8_t* data, std::size_t size, Convert convert) {
  typename PubSub::type sample;
  if (decode<PubSub>(data, size, sample)) convert(sample);
}

template <typename T>
void require_error_named(const Result<T>& converted) {
  if (!converted) require(!converted.error().message.empty(), "a converter names the field");
}

}  // namespace

int dds_samples(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t which = data[0] % kSampleTypes;
  ++data;
  --size;
  using namespace cdemo::msg;  // NOLINT: the generated type names
  switch (which) {
    case 0:  // the store
      decode_then<CorrectionSubmitPubSubType>(data, size, [](const auto& s) {
        auto r = store_service::from_msg(s, config());
        require_error_named(r);
        if (r) require_error_named(store::validate_request(r.value(), config()));
      });
      break;
    case 1:  // the store
      decode_then<CatchUpRequestPubSubType>(data, size, [](const auto&) {});
      break;
    case 2:  // robots (the live set), teacher station
      decode_then<CorrectionPubSubType>(data, size, [](const auto& s) {
        auto c = dds::from_msg(s, config());
        require_error_named(c);
        if (c) require_storable({c.value()});
      });
      break;
    case 3:  // robots (catch-up)
      decode_then<CatchUpCorrectionPubSubType>(data, size, [](const auto& s) {
        auto c = dds::from_msg(s.version(), config());
        require_error_named(c);
        if (c) require_storable({c.value()});
      });
      break;
    case 4:  // robots and the teacher station (store client)
      decode_then<CorrectionReplyPubSubType>(data, size, [](const auto&) {});
      break;
    case 5:  // robots, teacher station, experiment
      decode_then<StoreStatusPubSubType>(data, size, [](const auto&) {});
      break;
    case 6:  // teacher station
      decode_then<DecisionRequestPubSubType>(data, size, [](const auto& s) {
        require_error_named(station_link::request_from_msg(s, config()));
      });
      break;
    case 7:  // robots
      decode_then<TeacherFeedbackPubSubType>(data, size, [](const auto&) {});
      break;
    case 8:  // teacher station
      decode_then<RobotStatusPubSubType>(
          data, size, [](const auto& s) { (void)station_link::robot_from_msg(s); });
      break;
    case 9:  // teacher station (oracle)
      decode_then<WorldTruthPubSubType>(
          data, size, [](const auto& s) { require_error_named(station_link::truth_from_msg(s)); });
      break;
    case 10:  // experiment
      decode_then<TrialResultPubSubType>(data, size, [](const auto&) {});
      break;
    default:  // inside requests and corrections
      decode_then<ObservedStatePubSubType>(data, size, [](const auto& s) {
        auto state = dds::from_msg(s, config());
        require_error_named(state);
        if (state) require(state.value().time_ns >= 0, "time_ns is never negative");
      });
      break;
  }
  return 0;
}

int cli_import(const std::uint8_t* data, std::size_t size) {
  // One file per process, rewritten per input, as the CLI reads a file.
  static const std::string path = (std::filesystem::temp_directory_path() /
                                   ("cdemo_fuzz_import_" + std::to_string(::getpid()) + ".json"))
                                      .string();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  auto file = formats::read_corrections_file(path, config());
  if (!file) {
    require_named(file.error(), path, "import names the file");
    return 0;
  }
  std::vector<store::ChangeRequest> requests;
  std::uint64_t request_id = 0;
  for (const auto& c : file.value().corrections) {
    if (!c.live) continue;
    auto r = store::add_request(c);
    r.client_id = 1;
    r.request_id = ++request_id;
    requests.push_back(std::move(r));
  }
  store::StoreOptions options;
  options.db_path = ":memory:";
  auto opened = store::CorrectionStore::open(options);
  require(opened.ok(), "an in-memory store opens");
  const auto outcomes = opened.value()->commit(requests);
  require(outcomes.size() == requests.size(), "one outcome per request");
  for (const auto& out : outcomes) {
    require(out.status == store::ChangeOutcome::Status::kCommitted, "every imported add commits");
  }
  require(opened.value()->check().empty(), "the store's invariants hold after an import");
  return 0;
}

}  // namespace cdemo::input_fuzz
