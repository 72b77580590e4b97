// A hostile peer for the flood test: writes --count submissions as fast as it can,
// each with a new client id and request id, and never unregisters anything.
//   --keyed  writes them as a KEYED variant of CorrectionSubmit (same type and topic
//            name, a new key per sample), as a peer built from an older IDL or
//            another vendor's keyed type would. Keyless readers do not match it.
//   --rate   paces it (the flood test uses 25,000/s, five times what the store admits
//            from one writer: on 2 shared cores an unpaced flooder is a CPU hog
//            first, which no protocol can answer).
// Prints "wrote N matched M" at the end.
#include <cdemo/msg/cdemoPubSubTypes.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstring>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <random>
#include <thread>

#include "cdemo/core/free_space.hpp"
#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/participant.hpp"
#include "cdemo/dds/topics.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;

// CorrectionSubmit with (client_id, request_id) as its key again.
class KeyedSubmitType : public cdemo::msg::CorrectionSubmitPubSubType {
 public:
  KeyedSubmitType() { m_isGetKeyDefined = true; }
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool /*force_md5*/) override {
    const auto* s = static_cast<cdemo::msg::CorrectionSubmit*>(data);
    std::memset(handle->value, 0, 16);
    const std::uint32_t client = s->client_id();
    const std::uint64_t request = s->request_id();
    std::memcpy(handle->value, &client, sizeof(client));
    std::memcpy(handle->value + 4, &request, sizeof(request));
    return true;
  }
};

cdemo::msg::CorrectionSubmit submission(std::uint32_t i, std::mt19937_64& rng) {
  static const cdemo::core::DecisionConfig config;
  std::uniform_real_distribution<float> dist(0.0F, 4.0F);
  auto state = cdemo::core::make_open_state(config, 0.1F, 2.0F);
  for (auto& d : state.slot_dist) d = dist(rng);
  cdemo::msg::CorrectionSubmit s;
  s.client_id(0x7f000000U + i);
  s.request_id(i);
  s.incarnation(0xf100d000ULL + i);
  s.op(cdemo::msg::OP_ADD);
  s.point(cdemo::msg::DECISION_ACTION);
  s.state(cdemo::dds::to_msg(state));
  s.choice(cdemo::dds::to_msg(cdemo::core::Choice{cdemo::core::Action::kDribble, -1}));
  s.author_robot(99);
  s.teacher_id("flooder");
  return s;
}

fdds::DataWriter* make_writer(cdemo::dds::Participant& participant, bool keyed, int count) {
  fdds::Topic* topic =
      keyed ? participant.topic<KeyedSubmitType>(std::string(cdemo::dds::kCorrectionSubmitTopic))
            : participant.topic<cdemo::msg::CorrectionSubmitPubSubType>(
                  cdemo::dds::kCorrectionSubmitTopic);
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1;
  // Room for every key it writes: the point is to make the READER hold them.
  qos.resource_limits().max_instances = keyed ? count + 16 : 1;
  qos.resource_limits().max_samples = keyed ? count + 16 : 1;
  qos.resource_limits().max_samples_per_instance = 1;
  qos.resource_limits().allocated_samples = 64;
  return participant.publisher()->create_datawriter(topic, qos);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"store_flooder: floods cdemo/correction_submit (flood test)"};
  int domain = 0;
  int count = 150000;
  bool keyed = false;
  int wait_match_ms = 5000;
  double rate = 0;
  app.add_option("--domain", domain, "DDS domain")->required()->check(CLI::Range(0, 232));
  app.add_option("--count", count, "samples to write")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  app.add_flag("--keyed", keyed, "write a keyed variant of the type, a new key per sample");
  app.add_option("--wait-match-ms", wait_match_ms, "wait this long for a reader first")
      ->capture_default_str();
  app.add_option("--rate", rate, "samples a second at most (0: as fast as it can)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e8));
  CLI11_PARSE(app, argc, argv);

  cdemo::dds::DdsOptions options;
  options.domain_id = domain;
  cdemo::dds::Participant participant(options, "store_flooder");
  auto* writer = make_writer(participant, keyed, count);
  if (writer == nullptr) {
    std::fprintf(stderr, "store_flooder: cannot create the writer\n");
    return 1;
  }
  fdds::PublicationMatchedStatus matched{};
  for (int waited = 0; waited < wait_match_ms; waited += 50) {
    (void)writer->get_publication_matched_status(matched);
    if (matched.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::mt19937_64 rng(7);
  int written = 0;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 1; i <= count; ++i) {
    auto s = submission(static_cast<std::uint32_t>(i), rng);
    if (writer->write(&s)) ++written;
    if (rate > 0 && i % 500 == 0) {
      std::this_thread::sleep_until(start + std::chrono::duration<double>(i / rate));
    }
  }
  (void)writer->get_publication_matched_status(matched);
  std::printf("wrote %d matched %d\n", written, matched.current_count);
  std::fflush(stdout);
  participant.publisher()->delete_datawriter(writer);
  return 0;
}
