// TeacherDecisionMaker in this process against a real teacher_station process (or a
// hand-written DDS writer for bad answers), over loopback.
#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <memory>
#include <mutex>
#include <thread>

#include "cdemo/core/free_space.hpp"
#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/topics.hpp"
#include "cdemo/teacher_link/teacher_decision_maker.hpp"
#include "support/test_support.hpp"

namespace cdemo {
namespace {

using namespace std::chrono_literals;
using teacher_link::TeacherDecisionMaker;
using teacher_link::TeacherLinkConfig;
using teacher_link::TeacherMode;

dds::DdsOptions options() {
  dds::DdsOptions o;
  o.domain_id = test::unique_domain_id();
  return o;
}

// Records what would have gone to the store: corrections, and approvals apart.
struct Sink {
  std::mutex mutex;
  std::vector<core::Correction> corrections;
  std::vector<core::Correction> approvals;
  teacher_link::CorrectionSink fn() {
    return [this](const core::Correction& c) {
      std::lock_guard lock(mutex);
      (c.kind == core::CorrectionKind::kApproval ? approvals : corrections).push_back(c);
    };
  }
  std::size_t size() {
    std::lock_guard lock(mutex);
    return corrections.size();
  }
};

// A fixed lookup: one stored match of a chosen similarity.
class FixedLookup : public core::CorrectionLookup {
 public:
  explicit FixedLookup(std::optional<core::Match> match) : match_(std::move(match)) {}
  [[nodiscard]] std::optional<core::Match> best_match(
      core::DecisionPoint /*point*/, const core::ObservedState& /*state*/) const override {
    return match_;
  }

 private:
  std::optional<core::Match> match_;
};

class LogCapture {
 public:
  LogCapture() : sink_(std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(512)) {
    previous_ = spdlog::default_logger();
    auto logger = std::make_shared<spdlog::logger>("capture", sink_);
    logger->set_level(spdlog::level::debug);
    spdlog::set_default_logger(logger);
  }
  ~LogCapture() { spdlog::set_default_logger(previous_); }
  [[nodiscard]] bool contains(const std::string& text) const {
    for (const auto& line : sink_->last_formatted()) {
      if (line.find(text) != std::string::npos) return true;
    }
    return false;
  }

 private:
  std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink_;
  std::shared_ptr<spdlog::logger> previous_;
};

std::uint64_t request_id(std::uint64_t counter) {
  return (static_cast<std::uint64_t>(getpid()) << 32) | counter;
}

behavior::DecisionContext action_context(std::uint32_t robot, std::uint64_t counter) {
  core::DecisionConfig config;
  behavior::DecisionContext c;
  c.point = core::DecisionPoint::kAction;
  c.state = core::make_open_state(config, 0.1F, 2.0F);
  c.robot_id = robot;
  c.request_id = request_id(counter);
  return c;
}

behavior::DecisionContext direction_context(std::uint32_t robot, std::uint64_t counter) {
  auto c = action_context(robot, counter);
  c.point = core::DecisionPoint::kDribbleDirection;
  c.offered_slots = {4, 6, 7, 8, 10};
  return c;
}

std::unique_ptr<test::ChildProcess> start_station(const test::TempDir& dir,
                                                  const std::string& policy) {
  return std::make_unique<test::ChildProcess>(
      test::binary("teacher_station/teacher_station"),
      std::vector<std::string>{"--auto", policy, "--domain",
                               std::to_string(test::unique_domain_id()), "--teacher-id", "scripted",
                               "--log-level", "debug"},
      dir.file("station-" + policy));
}

TeacherLinkConfig link_config(std::chrono::milliseconds deadline) {
  TeacherLinkConfig config;
  config.deadline = deadline;
  return config;
}

TEST(TeacherLinkConfig, ValidateNamesTheKey) {
  TeacherLinkConfig config;
  config.deadline = 0ms;
  try {
    config.validate();
    FAIL() << "no throw";
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.key(), "deadline");
  }
  config = {};
  config.ask_band = -0.1;
  EXPECT_THROW(config.validate(), core::ConfigError);
  EXPECT_TRUE(teacher_link::parse_teacher_mode("ask").ok());
  EXPECT_FALSE(teacher_link::parse_teacher_mode("asks").ok());
  EXPECT_FALSE(teacher_link::parse_deadline_fallback("maybe").ok());
}

TEST(TeacherDecisionMaker, ApprovalsTakeTheProposalAndGoToTheStoreAsApprovals) {
  test::TempDir dir;
  auto station = start_station(dir, "approve-all");
  dds::Participant participant(options(), "robot");
  Sink sink;
  TeacherDecisionMaker maker(participant, 1, TeacherMode::kDemo, {}, link_config(3000ms), nullptr,
                             sink.fn());
  ASSERT_TRUE(test::wait_until([&] { return maker.teachers_matched() > 0; }, 10s));
  for (std::uint64_t i = 1; i <= 5; ++i) {
    auto decision = maker.decide(i % 2 == 0 ? direction_context(1, i) : action_context(1, i));
    EXPECT_EQ(decision.source, core::DecisionSource::kTeacher) << decision.reason;
    EXPECT_EQ(decision.final_choice, decision.hand_coded);
  }
  EXPECT_EQ(maker.stats().approvals, 5U);
  EXPECT_EQ(sink.size(), 0U);  // no correction
  std::lock_guard lock(sink.mutex);
  ASSERT_EQ(sink.approvals.size(), 5U);
  for (const auto& a : sink.approvals) {
    EXPECT_EQ(a.author_robot, 1U);
    EXPECT_EQ(a.teacher, "scripted");
  }
  EXPECT_EQ(sink.approvals[0].point, core::DecisionPoint::kAction);
  EXPECT_EQ(sink.approvals[1].point, core::DecisionPoint::kDribbleDirection);
}

// docs/topics.md, "Identities": the station echoes the request's incarnation, so a
// robot restarted under the same id can tell answers meant for its earlier life.
TEST(TeacherDecisionMaker, TheStationEchoesTheRequestsIncarnation) {
  test::TempDir dir;
  auto station = start_station(dir, "approve-all");
  dds::Participant participant(options(), "robot");
  std::mutex mutex;
  std::vector<std::uint64_t> asked;
  std::vector<std::uint64_t> echoed;
  Sink sink;
  TeacherDecisionMaker maker(participant, 1, TeacherMode::kDemo, {}, link_config(3000ms), nullptr,
                             sink.fn());
  // The observer's readers are made after the robot's: a TeacherFeedback reader made
  // before them in this process missed every answer in 2–3 runs of 15 (Fast DDS 2.9.1;
  // our programs have one reader per topic, so only tests meet it).
  dds::Reader<msg::DecisionRequestPubSubType> requests(
      participant, dds::kDecisionRequestTopic, dds::kCommandReaderProfile,
      [&](const msg::DecisionRequest& r, const auto&) {
        std::lock_guard lock(mutex);
        asked.push_back(r.incarnation());
      });
  dds::Reader<msg::TeacherFeedbackPubSubType> answers(
      participant, dds::kTeacherFeedbackTopic, dds::kCommandReaderProfile,
      [&](const msg::TeacherFeedback& f, const auto&) {
        std::lock_guard lock(mutex);
        echoed.push_back(f.incarnation());
      },
      {}, std::uint32_t{1});  // robot 1's answers, filtered by the writer as the robot's are
  ASSERT_TRUE(test::wait_until([&] { return maker.teachers_matched() > 0; }, 10s));
  ASSERT_TRUE(test::wait_until([&] { return answers.matched() > 0; }, 10s));
  // A reader that has matched a writer may not be matched by it yet, and these topics
  // are volatile: decide until the observer has seen a few answers (bounded).
  const auto seen_enough = [&] {
    std::lock_guard lock(mutex);
    return echoed.size() >= 3 && !asked.empty();
  };
  for (std::uint64_t i = 1; i <= 50 && !seen_enough(); ++i) {
    auto decision = maker.decide(action_context(1, i));
    EXPECT_EQ(decision.source, core::DecisionSource::kTeacher) << decision.reason;
  }
  (void)test::wait_until(seen_enough, 5s);
  std::lock_guard lock(mutex);
  ASSERT_TRUE(echoed.size() >= 3 && !asked.empty())
      << asked.size() << " requests and " << echoed.size()
      << " answers seen; answer writers matched: " << answers.matched()
      << ", request writers matched: " << requests.matched();
  EXPECT_NE(asked.front(), 0U);
  for (const auto incarnation : echoed) EXPECT_EQ(incarnation, asked.front());
}

TEST(TeacherDecisionMaker, RevisionsAreExecutedAndGoToTheStore) {
  test::TempDir dir;
  auto station = start_station(dir, "revise-all");
  dds::Participant participant(options(), "robot");
  Sink sink;
  TeacherDecisionMaker maker(participant, 2, TeacherMode::kDemo, {}, link_config(3000ms), nullptr,
                             sink.fn());
  ASSERT_TRUE(test::wait_until([&] { return maker.teachers_matched() > 0; }, 10s));
  auto action = maker.decide(action_context(2, 1));
  EXPECT_EQ(action.source, core::DecisionSource::kTeacher);
  EXPECT_NE(action.final_choice.action, action.hand_coded.action);
  auto direction = maker.decide(direction_context(2, 2));
  EXPECT_EQ(direction.source, core::DecisionSource::kTeacher);
  EXPECT_NE(direction.final_choice.slot, direction.hand_coded.slot);
  ASSERT_EQ(sink.size(), 2U);
  std::lock_guard lock(sink.mutex);
  EXPECT_EQ(sink.corrections[0].point, core::DecisionPoint::kAction);
  EXPECT_EQ(sink.corrections[0].choice, action.final_choice);
  EXPECT_EQ(sink.corrections[0].teacher, "scripted");
  EXPECT_EQ(sink.corrections[0].author_robot, 2U);
  EXPECT_EQ(sink.corrections[1].choice.slot, direction.final_choice.slot);
  const std::vector<int> offered = {4, 6, 7, 8, 10};
  EXPECT_NE(std::find(offered.begin(), offered.end(), direction.final_choice.slot), offered.end());
}

TEST(TeacherDecisionMaker, NoTeacherMeansTheDeadlineFallback) {
  LogCapture log;
  dds::Participant participant(options(), "robot");
  Sink sink;
  auto config = link_config(150ms);
  config.demo_fallback = teacher_link::DeadlineFallback::kCorrected;
  const core::Match match{77, 0.99, core::Choice{core::Action::kDribble, -1}, 7};
  TeacherDecisionMaker maker(participant, 3, TeacherMode::kDemo, {}, config,
                             std::make_shared<FixedLookup>(match), sink.fn());
  const auto start = std::chrono::steady_clock::now();
  auto decision = maker.decide(action_context(3, 1));
  EXPECT_GE(std::chrono::steady_clock::now() - start, 140ms);
  EXPECT_EQ(decision.source, core::DecisionSource::kDeadline);
  // The ha+cd fallback takes the stored correction above tau.
  EXPECT_EQ(decision.final_choice.action, core::Action::kDribble);
  EXPECT_EQ(maker.stats().deadline_misses, 1U);
  EXPECT_TRUE(log.contains("no teacher answer within 150 ms"));
  EXPECT_EQ(sink.size(), 0U);
}

TEST(TeacherDecisionMaker, AskModeAsksOnlyWhereTheStoreIsNotDecisive) {
  dds::Participant participant(options(), "robot");
  Sink sink;
  core::DecisionConfig decision_config;  // tau 0.9
  auto config = link_config(100ms);
  config.ask_band = 0.05;
  const core::Choice stored{core::Action::kDribble, -1};
  // Far above tau: acts like ha+cd without asking.
  TeacherDecisionMaker sure(participant, 4, TeacherMode::kAsk, decision_config, config,
                            std::make_shared<FixedLookup>(core::Match{1, 0.99, stored, 7}),
                            sink.fn());
  auto decision = sure.decide(action_context(4, 1));
  EXPECT_EQ(decision.source, core::DecisionSource::kCorrection);
  EXPECT_EQ(sure.stats().requests, 0U);
  EXPECT_EQ(sure.stats().not_asked, 1U);
  // Within the band of tau: asks (no teacher here, so the deadline passes).
  TeacherDecisionMaker unsure(participant, 5, TeacherMode::kAsk, decision_config, config,
                              std::make_shared<FixedLookup>(core::Match{1, 0.93, stored, 7}),
                              sink.fn());
  decision = unsure.decide(action_context(5, 1));
  EXPECT_EQ(unsure.stats().requests, 1U);
  EXPECT_EQ(decision.source, core::DecisionSource::kDeadline);
  // The ask fallback defaults to ha+cd: 0.93 > tau, so the stored choice.
  EXPECT_EQ(decision.final_choice, stored);
  // No match at all: asks.
  TeacherDecisionMaker empty(participant, 6, TeacherMode::kAsk, decision_config, config, nullptr,
                             sink.fn());
  (void)empty.decide(action_context(6, 1));
  EXPECT_EQ(empty.stats().requests, 1U);
}

// Answers the robot's requests with whatever `make` builds from them.
class HandWrittenTeacher {
 public:
  using Make = std::function<std::vector<msg::TeacherFeedback>(const msg::DecisionRequest&)>;
  HandWrittenTeacher(dds::Participant& participant, Make make)
      : writer_(participant, dds::kTeacherFeedbackTopic, dds::kCommandWriterProfile),
        reader_(participant, dds::kDecisionRequestTopic, dds::kCommandReaderProfile,
                [this, make = std::move(make)](const msg::DecisionRequest& request, const auto&) {
                  for (const auto& answer : make(request)) (void)writer_.write(answer);
                }) {}
  [[nodiscard]] int matched() const { return reader_.matched(); }

 private:
  dds::Writer<msg::TeacherFeedbackPubSubType> writer_;
  dds::Reader<msg::DecisionRequestPubSubType> reader_;
};

msg::TeacherFeedback feedback(std::uint32_t robot, std::uint64_t request, bool revise,
                              core::Choice choice) {
  msg::TeacherFeedback f;
  f.robot_id(robot);
  f.request_id(request);
  f.verdict(revise ? msg::VERDICT_REVISE : msg::VERDICT_APPROVE);
  f.revised(dds::to_msg(choice));
  f.teacher_id("mallory");
  return f;
}

TEST(TeacherDecisionMaker, BadAnswersAreIgnoredWithALogLineAndStoreNothing) {
  LogCapture log;
  dds::Participant robot_side(options(), "robot");
  dds::Participant teacher_side(options(), "teacher");
  dds::Writer<msg::TeacherFeedbackPubSubType> writer(teacher_side, dds::kTeacherFeedbackTopic,
                                                     dds::kCommandWriterProfile);
  Sink sink;
  TeacherDecisionMaker maker(robot_side, 7, TeacherMode::kDemo, {}, link_config(5000ms), nullptr,
                             sink.fn());
  ASSERT_TRUE(test::wait_until([&] { return writer.matched() > 0; }, 10s));
  const std::uint64_t id = request_id(1);
  // Answers to one request share a DDS instance (keep-last 1), so each bad answer
  // is sent only once the previous one has been judged.
  std::thread teacher([&] {
    const core::Choice slot99{core::Action::kDribble, 99};
    const core::Choice slot5{core::Action::kDribble, 5};  // in range, not offered
    auto bad_verdict = feedback(7, id, false, {});
    bad_verdict.verdict(static_cast<msg::FeedbackVerdict>(7));
    const std::vector<msg::TeacherFeedback> answers = {
        feedback(7, id + 1000, true, slot99),  // unknown request
        feedback(7, id, true, slot99),         // slot out of range
        feedback(7, id, true, slot5),          // slot not offered
        bad_verdict,
    };
    std::this_thread::sleep_for(100ms);  // the robot is waiting by now
    // Another robot's answer: the writer filters it out, so it never arrives.
    (void)writer.write(feedback(999, id, true, {core::Action::kDribble, 6}));
    for (const auto& answer : answers) {
      auto judged = [&] {
        const auto s = maker.stats();
        return s.rejected_answers + s.foreign_answers;
      };
      const auto before = judged();
      (void)writer.write(answer);
      (void)test::wait_until([&] { return judged() > before; }, 2s);
    }
    // Finally a good answer, so the test does not wait for the deadline.
    (void)writer.write(feedback(7, id, false, {}));
  });
  auto decision = maker.decide(direction_context(7, 1));
  teacher.join();
  EXPECT_EQ(decision.source, core::DecisionSource::kTeacher) << decision.reason;
  EXPECT_EQ(decision.final_choice, decision.hand_coded);
  EXPECT_EQ(sink.size(), 0U);
  const auto stats = maker.stats();
  EXPECT_EQ(stats.rejected_answers, 4U);
  EXPECT_EQ(stats.foreign_answers, 0U);
  EXPECT_EQ(stats.approvals, 1U);
  EXPECT_TRUE(log.contains("unknown request"));
  EXPECT_FALSE(log.contains("addressed to robot 999"));
  EXPECT_TRUE(log.contains("slot 99 is outside"));
  EXPECT_TRUE(log.contains("slot 5 was not offered"));
  EXPECT_TRUE(log.contains("unknown verdict 7"));
}

TEST(TeacherDecisionMaker, LateAnswersAreLoggedAndIgnored) {
  LogCapture log;
  dds::Participant robot_side(options(), "robot");
  dds::Participant teacher_side(options(), "teacher");
  std::mutex mutex;
  std::vector<msg::DecisionRequest> seen;
  HandWrittenTeacher teacher(teacher_side, [&](const msg::DecisionRequest& r) {
    std::lock_guard lock(mutex);
    seen.push_back(r);
    return std::vector<msg::TeacherFeedback>{};
  });
  Sink sink;
  TeacherDecisionMaker maker(robot_side, 8, TeacherMode::kDemo, {}, link_config(100ms), nullptr,
                             sink.fn());
  ASSERT_TRUE(test::wait_until([&] { return teacher.matched() > 0; }, 10s));
  auto decision = maker.decide(action_context(8, 1));
  EXPECT_EQ(decision.source, core::DecisionSource::kDeadline);
  // Now the teacher answers, too late.
  dds::Writer<msg::TeacherFeedbackPubSubType> late(teacher_side, dds::kTeacherFeedbackTopic,
                                                   dds::kCommandWriterProfile);
  ASSERT_TRUE(test::wait_until([&] { return late.matched() > 0; }, 10s));
  ASSERT_TRUE(late.write(feedback(8, request_id(1), true, {core::Action::kDribble, -1})));
  EXPECT_TRUE(test::wait_until([&] { return maker.stats().late_answers == 1; }, 5s));
  EXPECT_TRUE(log.contains("late answer"));
  EXPECT_EQ(sink.size(), 0U);
}

// Issue 14, "answers stall for about 3 s": in the first session after a station
// started, an answer sometimes came 2.96-2.99 s late, the heartbeat period of the
// command writer then: a sample written while two endpoints were still matching was
// dropped by the reader and repaired only at the next heartbeat. Fresh station, fresh
// robot, first answers at once, as robot_agent does (it asks as soon as a teacher
// has matched): every answer well under a second.
TEST(TeacherDecisionMaker, FirstAnswersAfterAStationStartsAreNotStalled) {
  constexpr int kStarts = 8;
  constexpr int kAsksPerStart = 4;
  std::vector<double> first_ms;
  double worst_ms = 0.0;
  for (int start = 0; start < kStarts; ++start) {
    test::TempDir dir;
    dds::Participant participant(options(), "robot");
    Sink sink;
    TeacherDecisionMaker maker(participant, 20 + static_cast<std::uint32_t>(start),
                               TeacherMode::kDemo, {}, link_config(3000ms), nullptr, sink.fn());
    // The robot is up first and waiting, as in a session whose station starts late.
    auto station = start_station(dir, "approve-all");
    ASSERT_TRUE(test::wait_until([&] { return maker.teachers_matched() > 0; }, 10s));
    for (int ask = 1; ask <= kAsksPerStart; ++ask) {
      const auto before = std::chrono::steady_clock::now();
      const auto decision = maker.decide(action_context(
          20 + static_cast<std::uint32_t>(start), static_cast<std::uint64_t>(start * 100 + ask)));
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - before)
              .count();
      EXPECT_EQ(decision.source, core::DecisionSource::kTeacher) << decision.reason;
      if (ask == 1) first_ms.push_back(ms);
      worst_ms = std::max(worst_ms, ms);
    }
  }
  std::string figures;
  for (double ms : first_ms) figures += std::to_string(static_cast<int>(ms)) + " ";
  std::printf("first-answer latency per station start (ms): %s; worst of all answers %.1f ms\n",
              figures.c_str(), worst_ms);
  EXPECT_LT(worst_ms, 1000.0) << "first answers (ms): " << figures;
}

TEST(TeacherDecisionMaker, RejectsBadConstructorArguments) {
  dds::Participant participant(options(), "robot");
  Sink sink;
  EXPECT_THROW(TeacherDecisionMaker(participant, 0, TeacherMode::kDemo, {}, {}, nullptr, sink.fn()),
               std::invalid_argument);
  EXPECT_THROW(TeacherDecisionMaker(participant, 1, TeacherMode::kDemo, {}, {}, nullptr, {}),
               std::invalid_argument);
  EXPECT_THROW(TeacherDecisionMaker(participant, 1, TeacherMode::kDemo, {}, link_config(0ms),
                                    nullptr, sink.fn()),
               core::ConfigError);
}

}  // namespace
}  // namespace cdemo
