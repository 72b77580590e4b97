// Issue 14, "never crash on what the network sends": a robot_agent and a
// teacher_station, as processes, get malformed samples built from raw bytes on every
// topic they read (a boolean byte other than 0/1, enumerations out of range, NaN,
// sequences past their bound, truncated payloads, a bad encapsulation), and must go on
// running and serving each other.
#include <cdemo/msg/cdemoPubSubTypes.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <cstring>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <functional>
#include <limits>
#include <mutex>
#include <set>
#include <thread>

#include "cdemo/core/free_space.hpp"
#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/participant.hpp"
#include "cdemo/dds/topics.hpp"
#include "support/test_support.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;
namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using Bytes = std::vector<std::uint8_t>;

constexpr std::uint32_t kRobotId = 7;
constexpr std::uint32_t kRobotClientId = 0x40000000U + kRobotId;  // agent_app's store client

// A sample that is a byte buffer, sent verbatim: the payload is whatever the test
// built, encapsulation header included.
struct RawSample {
  Bytes bytes;
};

// Registered under a real type's name, with its key kind (a keyed and a keyless
// endpoint do not match), so that the real readers take these bytes for their type.
class RawBytesType : public fdds::TopicDataType {
 public:
  RawBytesType(const std::string& name, bool keyed) {
    setName(name.c_str());
    m_typeSize = 8192;
    m_isGetKeyDefined = keyed;
  }
  bool serialize(void* data, SerializedPayload_t* payload) override {
    const auto& bytes = static_cast<RawSample*>(data)->bytes;
    if (bytes.size() > payload->max_size) return false;
    std::memcpy(payload->data, bytes.data(), bytes.size());
    payload->length = static_cast<std::uint32_t>(bytes.size());
    payload->encapsulation = bytes.size() > 1 && bytes[1] == 0 ? CDR_BE : CDR_LE;
    return true;
  }
  bool deserialize(SerializedPayload_t* /*payload*/, void* /*data*/) override { return false; }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    return
        [data] { return static_cast<std::uint32_t>(static_cast<RawSample*>(data)->bytes.size()); };
  }
  void* createData() override { return new RawSample(); }
  void deleteData(void* data) override { delete static_cast<RawSample*>(data); }
  // Every sample its own instance, so that no reader's keep-last 1 folds them.
  bool getKey(void* /*data*/, InstanceHandle_t* handle, bool /*force_md5*/) override {
    if (!m_isGetKeyDefined) return false;
    const std::uint64_t n = ++next_key_;
    std::memset(handle->value, 0, sizeof(handle->value));
    std::memcpy(handle->value, &n, sizeof(n));
    handle->value[15] = 0x5a;
    return true;
  }

 private:
  std::uint64_t next_key_ = 0;
};

// What the real (generated) type writes for `sample`: encapsulation header and body.
template <typename PubSubType>
Bytes serialized(const typename PubSubType::type& sample) {
  PubSubType type;
  SerializedPayload_t payload(
      type.getSerializedSizeProvider(const_cast<typename PubSubType::type*>(&sample))());
  EXPECT_TRUE(type.serialize(const_cast<typename PubSubType::type*>(&sample), &payload));
  return Bytes(payload.data, payload.data + payload.length);
}

// `a` with the bytes where it first differs from `b` replaced by `patch`: finds a
// field's offset by serializing two samples that differ only in that field.
Bytes patch_first_difference(Bytes a, const Bytes& b, const Bytes& patch) {
  std::size_t i = 0;
  while (i < a.size() && i < b.size() && a[i] == b[i]) ++i;
  EXPECT_LT(i, a.size()) << "the two samples do not differ";
  for (std::size_t k = 0; k < patch.size() && i + k < a.size(); ++k) a[i + k] = patch[k];
  return a;
}

// Malformations of any valid payload: truncations (the first member kept where the
// length allows, so the first-member filter lets them through) and a bad header.
std::vector<Bytes> broken_framings(const Bytes& valid) {
  std::vector<Bytes> out;
  for (std::size_t length : {valid.size() - 1, valid.size() / 2, std::size_t{9}, std::size_t{4}}) {
    if (length < valid.size()) out.emplace_back(valid.begin(), valid.begin() + length);
  }
  Bytes bad_header = valid;
  bad_header[1] = 0x7f;  // no such CDR representation
  out.push_back(bad_header);
  return out;
}

// Malformed payloads of one type: its framings, plus samples that decode but carry a
// bad value (`bad_values`), plus byte patches (a boolean 2, a huge sequence length).
template <typename PubSubType>
std::vector<Bytes> malformed(
    const typename PubSubType::type& valid,
    const std::vector<typename PubSubType::type>& bad_values,
    const std::vector<std::pair<typename PubSubType::type, Bytes>>& patches) {
  const Bytes good = serialized<PubSubType>(valid);
  std::vector<Bytes> out = broken_framings(good);
  for (const auto& bad : bad_values) out.push_back(serialized<PubSubType>(bad));
  for (const auto& [other, patch] : patches) {
    out.push_back(patch_first_difference(good, serialized<PubSubType>(other), patch));
  }
  return out;
}

const Bytes kBadBoolean = {0x02};
const Bytes kHugeLength = {0xf0, 0xff, 0xff, 0x7f};
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

msg::ObservedState valid_state() {
  core::DecisionConfig config;
  auto state = core::make_open_state(config, 0.1F, 2.0F);
  state.goal_flags.assign(state.goal_flags.size(), 0);
  state.robot_id = kRobotId;
  return dds::to_msg(state);
}

msg::Correction valid_correction() {
  msg::Correction c;
  c.correction_id(424242);
  c.point(msg::DECISION_ACTION);
  c.state(valid_state());
  c.choice().action(msg::ACTION_SHOOT);
  c.choice().slot(-1);
  c.teacher_id("scripted");
  c.revision(1);
  c.version(1);
  c.status(msg::CORRECTION_LIVE);
  return c;
}

// Variants of a type holding an ObservedState: a goal flag true (to find its byte), a
// longer slot sequence (to find its length), NaN and too many slots.
template <typename Sample, typename Get>
void state_variants(const Sample& valid, Get state_of, std::vector<Sample>& bad_values,
                    std::vector<std::pair<Sample, Bytes>>& patches) {
  Sample flag = valid;
  auto flags = state_of(flag).goal_flags();
  flags[0] = true;
  state_of(flag).goal_flags(flags);
  patches.emplace_back(flag, kBadBoolean);
  Sample longer = valid;
  auto slots = state_of(longer).slot_dist();
  slots.push_back(1.0F);
  state_of(longer).slot_dist(slots);
  patches.emplace_back(longer, kHugeLength);
  Sample nan = valid;
  slots = state_of(nan).slot_dist();
  slots[3] = kNaN;
  state_of(nan).slot_dist(slots);
  bad_values.push_back(nan);
  Sample too_many = valid;
  state_of(too_many).slot_dist(std::vector<float>(40, 1.0F));
  bad_values.push_back(too_many);
}

std::vector<Bytes> malformed_requests() {
  msg::DecisionRequest valid;
  valid.robot_id(kRobotId);
  valid.request_id(1);
  valid.point(msg::DECISION_DRIBBLE_DIRECTION);
  valid.state(valid_state());
  valid.proposal().action(msg::ACTION_DRIBBLE);
  valid.proposal().slot(4);
  valid.match_choice().slot(-1);
  valid.deadline_ns(dds::wall_clock_ns() + 60'000'000'000ULL);
  valid.mode("demo");
  valid.offered_slots({4, 5});
  std::vector<msg::DecisionRequest> bad;
  std::vector<std::pair<msg::DecisionRequest, Bytes>> patches;
  auto with = [&](auto change) {
    auto s = valid;
    change(s);
    return s;
  };
  bad.push_back(with([](auto& s) { s.point(static_cast<msg::DecisionPoint>(77)); }));
  bad.push_back(with([](auto& s) { s.proposal().action(static_cast<msg::Action>(77)); }));
  bad.push_back(with([](auto& s) {
    s.has_match(true);
    s.match_similarity(kNaN);
  }));
  bad.push_back(with([](auto& s) { s.offered_slots(std::vector<std::int16_t>(40, 4)); }));
  patches.emplace_back(with([](auto& s) { s.has_match(true); }), kBadBoolean);
  state_variants(
      valid, [](msg::DecisionRequest& s) -> msg::ObservedState& { return s.state(); }, bad,
      patches);
  return malformed<msg::DecisionRequestPubSubType>(valid, bad, patches);
}

std::vector<Bytes> malformed_feedback() {
  msg::TeacherFeedback valid;
  valid.robot_id(kRobotId);
  valid.request_id(1);
  valid.verdict(msg::VERDICT_REVISE);
  valid.revised().action(msg::ACTION_DRIBBLE);
  valid.revised().slot(3);
  valid.teacher_id("mallory");
  std::vector<msg::TeacherFeedback> bad;
  auto s = valid;
  s.verdict(static_cast<msg::FeedbackVerdict>(77));
  bad.push_back(s);
  s = valid;
  s.revised().action(static_cast<msg::Action>(77));
  bad.push_back(s);
  s = valid;
  s.revised().slot(9999);
  bad.push_back(s);
  return malformed<msg::TeacherFeedbackPubSubType>(valid, bad, {});
}

std::vector<Bytes> malformed_robot_status() {
  msg::RobotStatus valid;
  valid.robot_id(kRobotId + 1);
  valid.mode("demo");
  std::vector<msg::RobotStatus> bad;
  auto s = valid;
  s.pose_x(kNaN);
  bad.push_back(s);
  s = valid;
  s.ball_seen(true);
  return malformed<msg::RobotStatusPubSubType>(valid, bad, {{s, kBadBoolean}});
}

std::vector<Bytes> malformed_truth() {
  msg::WorldTruth valid;
  valid.robot_id(kRobotId);
  valid.request_id(1);
  valid.defender_x({1.0F});
  valid.defender_y({1.0F});
  std::vector<msg::WorldTruth> bad;
  auto s = valid;
  s.ball_x(kNaN);
  bad.push_back(s);
  s = valid;
  s.defender_x(std::vector<float>(20, 1.0F));
  s.defender_y(std::vector<float>(20, 1.0F));
  bad.push_back(s);
  s = valid;
  s.defender_x({1.0F, 2.0F});
  return malformed<msg::WorldTruthPubSubType>(valid, bad, {{s, kHugeLength}});
}

std::vector<Bytes> malformed_corrections() {
  const auto valid = valid_correction();
  std::vector<msg::Correction> bad;
  std::vector<std::pair<msg::Correction, Bytes>> patches;
  auto s = valid;
  s.point(static_cast<msg::DecisionPoint>(77));
  bad.push_back(s);
  s = valid;
  s.status(static_cast<msg::CorrectionStatus>(77));
  bad.push_back(s);
  state_variants(
      valid, [](msg::Correction& c) -> msg::ObservedState& { return c.state(); }, bad, patches);
  return malformed<msg::CorrectionPubSubType>(valid, bad, patches);
}

std::vector<Bytes> malformed_catch_up() {
  msg::CatchUpCorrection valid;
  valid.client_id(kRobotClientId);
  valid.revision(1);
  valid.version(valid_correction());
  std::vector<msg::CatchUpCorrection> bad;
  std::vector<std::pair<msg::CatchUpCorrection, Bytes>> patches;
  auto s = valid;
  s.version().status(static_cast<msg::CorrectionStatus>(77));
  bad.push_back(s);
  state_variants(
      valid, [](msg::CatchUpCorrection& c) -> msg::ObservedState& { return c.version().state(); },
      bad, patches);
  return malformed<msg::CatchUpCorrectionPubSubType>(valid, bad, patches);
}

std::vector<Bytes> malformed_replies(std::uint32_t client_id) {
  msg::CorrectionReply valid;
  valid.client_id(client_id);
  valid.request_id(1);
  valid.status(msg::REPLY_COMMITTED);
  valid.conflicts({1});
  std::vector<msg::CorrectionReply> bad;
  auto s = valid;
  s.status(static_cast<msg::ReplyStatus>(77));
  bad.push_back(s);
  s = valid;
  s.conflicts(std::vector<std::uint64_t>(40, 1));
  bad.push_back(s);
  s = valid;
  s.conflicts({1, 2});
  return malformed<msg::CorrectionReplyPubSubType>(valid, bad, {{s, kHugeLength}});
}

std::vector<Bytes> malformed_store_status() {
  msg::StoreStatus valid;
  valid.store_id(1);
  valid.revision(1);
  valid.health(msg::STORE_HEALTHY);
  std::vector<msg::StoreStatus> bad;
  auto s = valid;
  s.health(static_cast<msg::StoreHealth>(77));
  bad.push_back(s);
  return malformed<msg::StoreStatusPubSubType>(valid, bad, {});
}

// Writes raw payloads on real topics from a participant of its own (a dds::Participant
// refuses to register an unsafe type under a name it uses).
class Attacker {
 public:
  explicit Attacker(const dds::DdsOptions& options) : participant_(options, "attacker") {}
  ~Attacker() {
    for (auto* writer : writers_) participant_.publisher()->delete_datawriter(writer);
    for (auto* topic : topics_) participant_.raw()->delete_topic(topic);
  }
  Attacker(const Attacker&) = delete;
  Attacker& operator=(const Attacker&) = delete;

  template <typename PubSubType>
  void add(const std::string& topic_name, const std::string& profile, std::vector<Bytes> payloads) {
    PubSubType real;
    fdds::TypeSupport type(new RawBytesType(real.getName(), real.m_isGetKeyDefined));
    ASSERT_EQ(type.register_type(participant_.raw()), ReturnCode_t::RETCODE_OK);
    auto* topic =
        participant_.raw()->create_topic(topic_name, real.getName(), fdds::TOPIC_QOS_DEFAULT);
    ASSERT_NE(topic, nullptr);
    topics_.push_back(topic);
    auto* writer = participant_.publisher()->create_datawriter_with_profile(topic, profile);
    ASSERT_NE(writer, nullptr);
    writers_.push_back(writer);
    batches_.push_back({topic_name, writer, std::move(payloads)});
  }
  // Waits until every writer has a reader (the two processes are up), then writes.
  [[nodiscard]] bool matched_all(std::chrono::milliseconds timeout) const {
    return test::wait_until(
        [&] {
          for (auto* writer : writers_) {
            fdds::PublicationMatchedStatus status;
            if (writer->get_publication_matched_status(status) != ReturnCode_t::RETCODE_OK ||
                status.current_count == 0) {
              return false;
            }
          }
          return true;
        },
        timeout);
  }
  // The topics whose writer has no reader yet, for a failure message.
  [[nodiscard]] std::string unmatched() const {
    std::string out;
    for (const auto& batch : batches_) {
      fdds::PublicationMatchedStatus status;
      if (batch.writer->get_publication_matched_status(status) != ReturnCode_t::RETCODE_OK ||
          status.current_count == 0) {
        out += batch.topic + " ";
      }
    }
    return out;
  }
  std::size_t send_all() {
    std::size_t sent = 0;
    for (auto& batch : batches_) {
      for (auto& bytes : batch.payloads) {
        RawSample sample{bytes};
        if (batch.writer->write(&sample)) ++sent;
      }
    }
    return sent;
  }
  [[nodiscard]] std::string summary() const {
    std::string out;
    for (const auto& batch : batches_) {
      out += batch.topic + ": " + std::to_string(batch.payloads.size()) + " payloads\n";
    }
    return out;
  }

 private:
  struct Batch {
    std::string topic;
    fdds::DataWriter* writer;
    std::vector<Bytes> payloads;
  };
  dds::Participant participant_;
  std::vector<fdds::Topic*> topics_;
  std::vector<fdds::DataWriter*> writers_;
  std::vector<Batch> batches_;
};

// Watches the robot's requests and the station's answers to them.
class Observer {
 public:
  explicit Observer(const dds::DdsOptions& options)
      : participant_(options, "observer"),
        requests_(participant_, dds::kDecisionRequestTopic, dds::kCommandReaderProfile,
                  [this](const msg::DecisionRequest& r, const auto&) {
                    std::lock_guard lock(mutex_);
                    if (r.robot_id() == kRobotId && watching_) asked_.insert(r.request_id());
                  }),
        answers_(participant_, dds::kTeacherFeedbackTopic, dds::kCommandReaderProfile,
                 [this](const msg::TeacherFeedback& f, const auto&) {
                   std::lock_guard lock(mutex_);
                   if (asked_.count(f.request_id()) != 0) ++answered_;
                 }) {}
  void start_watching() {
    std::lock_guard lock(mutex_);
    watching_ = true;
    asked_.clear();
    answered_ = 0;
  }
  [[nodiscard]] int answered() {
    std::lock_guard lock(mutex_);
    return answered_;
  }

 private:
  dds::Participant participant_;
  std::mutex mutex_;
  bool watching_ = false;
  std::set<std::uint64_t> asked_;
  int answered_ = 0;
  dds::Reader<msg::DecisionRequestPubSubType> requests_;
  dds::Reader<msg::TeacherFeedbackPubSubType> answers_;
};

TEST(MalformedSamples, RobotAndStationSurviveThemAndKeepServingEachOther) {
  test::TempDir dir;
  dds::DdsOptions options;
  options.domain_id = test::unique_domain_id();
  const std::string domain = std::to_string(options.domain_id);
  test::ChildProcess station(test::binary("teacher_station/teacher_station"),
                             {"--auto", "approve-all", "--domain", domain, "--teacher-id",
                              "scripted", "--log-level", "info"},
                             dir.file("station"));
  test::ChildProcess robot(
      test::binary("robot_agent/app/robot_agent"),
      {"--scenario", test::source_path("scenarios/case1.yaml"), "--trials", "100000", "--mode",
       "demo", "--robot-id", std::to_string(kRobotId), "--domain", domain, "--no-plot",
       "--no-progress", "--wait-store-ms", "100", "--deadline-ms", "3000"},
      dir.file("robot"));
  Attacker attacker(options);
  using namespace dds;
  // What robot_agent reads.
  attacker.add<msg::TeacherFeedbackPubSubType>(kTeacherFeedbackTopic, kCommandWriterProfile,
                                               malformed_feedback());
  attacker.add<msg::CatchUpCorrectionPubSubType>(kCatchUpCorrectionsTopic, kCommandWriterProfile,
                                                 malformed_catch_up());
  // What both read: robot and station (store client id 0x40000000|pid there, whose
  // filtered reader these do not reach; its unfiltered readers get all of them).
  auto replies = malformed_replies(kRobotClientId);
  attacker.add<msg::CorrectionReplyPubSubType>(kCorrectionReplyTopic, kCommandWriterProfile,
                                               replies);
  attacker.add<msg::CorrectionPubSubType>(kCorrectionsTopic, kCorrectionsWriterProfile,
                                          malformed_corrections());
  attacker.add<msg::StoreStatusPubSubType>(kStoreStatusTopic, kStatusWriterProfile,
                                           malformed_store_status());
  // What teacher_station reads.
  attacker.add<msg::DecisionRequestPubSubType>(kDecisionRequestTopic, kCommandWriterProfile,
                                               malformed_requests());
  attacker.add<msg::RobotStatusPubSubType>(kRobotStatusTopic, kStatusWriterProfile,
                                           malformed_robot_status());
  attacker.add<msg::WorldTruthPubSubType>(kWorldTruthTopic, kCommandWriterProfile,
                                          malformed_truth());
  ASSERT_TRUE(attacker.matched_all(20s))
      << "robot or station not up; no reader on " << attacker.unmatched() << "\n"
      << robot.stderr_text() << station.stderr_text();

  for (int round = 0; round < 3; ++round) {
    EXPECT_GT(attacker.send_all(), 0U);
    std::this_thread::sleep_for(200ms);
  }
  std::this_thread::sleep_for(1s);
  EXPECT_TRUE(robot.running()) << "robot_agent died:\n" << robot.stderr_text();
  EXPECT_TRUE(station.running()) << "teacher_station died:\n" << station.stderr_text();
  ASSERT_TRUE(robot.running() && station.running()) << attacker.summary();

  // Still serving each other: requests asked after the flood are answered. The observer
  // joins only now, so that the flood (volatile) never reaches this process's readers.
  Observer observer(options);
  observer.start_watching();
  EXPECT_TRUE(test::wait_until([&] { return observer.answered() >= 3; }, 30s))
      << "answers after the flood: " << observer.answered() << "\n"
      << robot.stderr_text() << station.stderr_text();
  EXPECT_TRUE(robot.running());
  EXPECT_TRUE(station.running());
  const std::string logs =
      robot.stderr_text() + robot.stdout_text() + station.stderr_text() + station.stdout_text();
  EXPECT_NE(logs.find("refused a sample on cdemo/decision_request"), std::string::npos) << logs;
  EXPECT_NE(logs.find("refused a sample on cdemo/teacher_feedback"), std::string::npos) << logs;
  // A clean stop on SIGTERM and nothing else: 130 for the robot (stopped mid-run), 0 for
  // the station. Not merely "not SIGABRT or SIGSEGV": an ASan exit (1), a TSan exit (66)
  // or a SIGBUS passed that (issue 26).
  EXPECT_EQ(robot.terminate(5s), 130) << robot.stderr_text();
  EXPECT_EQ(station.terminate(5s), 0) << station.stderr_text();
}

}  // namespace
}  // namespace cdemo
