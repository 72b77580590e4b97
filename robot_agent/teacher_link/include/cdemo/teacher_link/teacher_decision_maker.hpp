#pragma once

#include <cdemo/msg/cdemoPubSubTypes.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "cdemo/behavior/decision_maker.hpp"
#include "cdemo/core/reuse.hpp"
#include "cdemo/dds/participant.hpp"
#include "cdemo/teacher_link/teacher_link_config.hpp"

namespace cdemo::teacher_link {

// Takes a correction the teacher gave, or an approval (kind kApproval: the approved
// proposal), for the store. Called on the robot's decision thread, so it must not
// block (StoreClient::add_async fits).
using CorrectionSink = std::function<void(const core::Correction&)>;

// Where in the robot's session a decision is (DecisionRequest.trial, sim_time_s,
// session_time_s): given by whoever runs the trials.
struct SessionTime {
  std::uint32_t trial = 0;
  double sim_time_s = 0.0;
  double session_time_s = 0.0;
};
using SessionClock = std::function<SessionTime()>;

struct TeacherLinkStats {
  std::uint64_t requests = 0;   // decision requests published
  std::uint64_t not_asked = 0;  // ask mode: decided alone
  std::uint64_t approvals = 0;
  std::uint64_t revisions = 0;
  std::uint64_t deadline_misses = 0;   // no valid answer before the deadline
  std::uint64_t late_answers = 0;      // answers for requests already decided
  std::uint64_t rejected_answers = 0;  // answers for this robot that failed validation
  std::uint64_t foreign_answers = 0;   // answers addressed to other robot ids
  std::uint64_t reused_ids = 0;        // requests whose id was used before (a caller bug)
};

// Modes demo and ask (Section IV-A, and a Confidence-Based-Autonomy-like variant):
// publishes a DecisionRequest, waits for the matching TeacherFeedback until the
// deadline and turns it into a decision. Revisions go to the correction sink as
// corrections, approvals as approvals (their own kind in the store, never counted as
// corrections). Thread-safe; decide() is meant for one FSM thread.
class TeacherDecisionMaker : public behavior::DecisionMaker {
 public:
  // `corrections` may be null (no stored corrections). Throws core::ConfigError for
  // a bad configuration, std::invalid_argument for a robot id of 0 or an empty
  // sink, std::runtime_error when the DDS entities cannot be made.
  TeacherDecisionMaker(dds::Participant& participant, std::uint32_t robot_id, TeacherMode mode,
                       const core::DecisionConfig& decision_config, const TeacherLinkConfig& config,
                       std::shared_ptr<const core::CorrectionLookup> corrections,
                       CorrectionSink sink);
  ~TeacherDecisionMaker() override;
  TeacherDecisionMaker(const TeacherDecisionMaker&) = delete;
  TeacherDecisionMaker& operator=(const TeacherDecisionMaker&) = delete;

  [[nodiscard]] core::Decision decide(const behavior::DecisionContext& context) override;

  // Wakes a waiting decide() and makes later ones fall back at once, for shutdown.
  void shutdown();

  // Stamps each request with the session's time (default: trial 0, the state's time).
  // Set before the first decide().
  void set_session_clock(SessionClock clock) { clock_ = std::move(clock); }
  // Called after a revision or an approval went to the sink and before decide()
  // returns, on the decision thread; may block. The reproducible demonstration waits there until
  // the store has committed the revision, so that the store numbers corrections in the order the
  // teacher gave them (docs/algorithms.md, "Reproducible by construction").
  void set_after_revision(std::function<void()> hook) { after_revision_ = std::move(hook); }
  // Called after every answer (approval or revision, after the revision's hook) and
  // before decide() returns, on the decision thread; may block. The reproducible ask
  // mode waits there until its correction set holds everything the store has
  // committed, since it decides alone from that set until it next asks.
  void set_after_answer(std::function<void()> hook) { after_answer_ = std::move(hook); }

  [[nodiscard]] TeacherLinkStats stats() const;
  // Teacher stations currently subscribed to this robot's requests and publishing
  // answers this robot hears (the smaller of the two matched counts).
  [[nodiscard]] int teachers_matched() const;
  [[nodiscard]] TeacherMode mode() const { return mode_; }

 private:
  struct Pending {
    std::uint64_t request_id = 0;
    core::DecisionPoint point = core::DecisionPoint::kAction;
    std::vector<int> offered_slots;
    bool answered = false;
    bool revise = false;
    core::Choice revised;
    std::string teacher;
  };
  enum class Outcome { kAnswered, kExpired };

  void on_feedback(const msg::TeacherFeedback& feedback);
  // What goes to the sink: `choice` in the context's state, by `teacher`.
  [[nodiscard]] core::Correction record_of(const behavior::DecisionContext& context,
                                           const core::Choice& choice, const std::string& teacher,
                                           core::CorrectionKind kind) const;
  [[nodiscard]] bool should_ask(const core::Decision& corrected) const;
  [[nodiscard]] core::Decision fallback_decision(const core::Decision& corrected,
                                                 std::string reason) const;
  void remember(std::uint64_t request_id, Outcome outcome);
  [[nodiscard]] msg::DecisionRequest make_request(const behavior::DecisionContext& context,
                                                  const core::Decision& corrected,
                                                  const core::Choice& proposal,
                                                  const std::vector<int>& offered) const;
  // Waits (lock held) until answered, shut down or the deadline, republishing the
  // request every config_.republish.
  void wait_for_answer(std::unique_lock<std::mutex>& lock, const msg::DecisionRequest& request);

  std::uint32_t robot_id_;
  std::uint64_t incarnation_;  // random per run: tells this life's answers from an earlier one's
  TeacherMode mode_;
  core::DecisionConfig decision_config_;
  TeacherLinkConfig config_;
  core::CorrectiveDecider decider_;
  std::shared_ptr<const core::CorrectionLookup> corrections_;
  CorrectionSink sink_;
  SessionClock clock_;
  std::function<void()> after_revision_;
  std::function<void()> after_answer_;

  mutable std::mutex mutex_;
  std::condition_variable answered_;
  std::optional<Pending> pending_;
  bool shut_down_ = false;
  TeacherLinkStats stats_;
  std::unordered_map<std::uint64_t, Outcome> past_;
  std::deque<std::uint64_t> past_order_;

  // Declared last: their callbacks use the members above, so they go first.
  std::unique_ptr<dds::Writer<msg::DecisionRequestPubSubType>> request_writer_;
  std::unique_ptr<dds::Reader<msg::TeacherFeedbackPubSubType>> feedback_reader_;
};

}  // namespace cdemo::teacher_link
