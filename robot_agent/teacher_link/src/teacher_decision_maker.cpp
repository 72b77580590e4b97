#include "cdemo/teacher_link/teacher_decision_maker.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/identity.hpp"
#include "cdemo/dds/topics.hpp"

namespace cdemo::teacher_link {
namespace {

std::vector<int> offered_or_all(const behavior::DecisionContext& context, int slot_count) {
  if (context.point != core::DecisionPoint::kDribbleDirection) return {};
  std::vector<int> slots;
  for (int slot : context.offered_slots) {
    if (slot >= 0 && slot < slot_count &&
        std::find(slots.begin(), slots.end(), slot) == slots.end()) {
      slots.push_back(slot);
    }
  }
  if (slots.empty()) {
    // Offering nothing would leave the teacher no way to revise; offer the whole fan.
    for (int slot = 0; slot < slot_count; ++slot) slots.push_back(slot);
  }
  return slots;
}

}  // namespace

TeacherDecisionMaker::TeacherDecisionMaker(
    dds::Participant& participant, std::uint32_t robot_id, TeacherMode mode,
    const core::DecisionConfig& decision_config, const TeacherLinkConfig& config,
    std::shared_ptr<const core::CorrectionLookup> corrections, CorrectionSink sink)
    : robot_id_(robot_id),
      incarnation_(dds::random_incarnation()),
      mode_(mode),
      decision_config_(decision_config),
      config_(config),
      decider_(decision_config),
      corrections_(std::move(corrections)),
      sink_(std::move(sink)) {
  config_.validate();
  if (robot_id_ == 0) throw std::invalid_argument("TeacherDecisionMaker: robot_id must be > 0");
  if (!sink_) throw std::invalid_argument("TeacherDecisionMaker: correction sink is empty");
  request_writer_ = std::make_unique<dds::Writer<msg::DecisionRequestPubSubType>>(
      participant, dds::kDecisionRequestTopic, dds::kCommandWriterProfile);
  feedback_reader_ = std::make_unique<dds::Reader<msg::TeacherFeedbackPubSubType>>(
      participant, dds::kTeacherFeedbackTopic, dds::kCommandReaderProfile,
      [this](const msg::TeacherFeedback& feedback, const auto&) { on_feedback(feedback); },
      dds::Reader<msg::TeacherFeedbackPubSubType>::OnLiveliness{}, robot_id_);
}

TeacherDecisionMaker::~TeacherDecisionMaker() {
  shutdown();
  // Stop the callbacks before the state they use goes away.
  feedback_reader_.reset();
  request_writer_.reset();
}

void TeacherDecisionMaker::shutdown() {
  {
    std::lock_guard lock(mutex_);
    shut_down_ = true;
  }
  answered_.notify_all();
}

TeacherLinkStats TeacherDecisionMaker::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

int TeacherDecisionMaker::teachers_matched() const {
  // Both ways: a station whose answers this robot cannot hear yet is not there. An
  // answer that arrives before the reader has matched the station's writer is dropped
  // and repaired only at the writer's next heartbeat.
  return std::min(request_writer_->matched(), feedback_reader_->matched());
}

bool TeacherDecisionMaker::should_ask(const core::Decision& corrected) const {
  if (mode_ == TeacherMode::kDemo) return true;
  const double tau = decision_config_.tau;
  if (!corrected.best_match || corrected.best_match->similarity <= tau) return true;
  return std::abs(corrected.best_match->similarity - tau) <= config_.ask_band;
}

core::Decision TeacherDecisionMaker::fallback_decision(const core::Decision& corrected,
                                                       std::string reason) const {
  core::Decision out = corrected;
  out.source = core::DecisionSource::kDeadline;
  if (config_.fallback(mode_) == DeadlineFallback::kHandCoded) {
    out.final_choice = corrected.hand_coded;
  }
  out.reason = std::move(reason) + "; fell back to the " +
               std::string(to_string(config_.fallback(mode_))) + " choice";
  return out;
}

void TeacherDecisionMaker::remember(std::uint64_t request_id, Outcome outcome) {
  if (past_.emplace(request_id, outcome).second) past_order_.push_back(request_id);
  while (past_order_.size() > config_.remembered_requests) {
    past_.erase(past_order_.front());
    past_order_.pop_front();
  }
}

msg::DecisionRequest TeacherDecisionMaker::make_request(const behavior::DecisionContext& context,
                                                        const core::Decision& corrected,
                                                        const core::Choice& proposal,
                                                        const std::vector<int>& offered) const {
  msg::DecisionRequest request;
  request.robot_id(robot_id_);
  request.request_id(context.request_id);
  request.incarnation(incarnation_);
  request.point(dds::to_msg(context.point));
  request.state(dds::to_msg(context.state));
  request.proposal(dds::to_msg(proposal));
  request.has_match(corrected.best_match.has_value());
  if (corrected.best_match) {
    request.match_correction_id(corrected.best_match->correction_id);
    request.match_similarity(static_cast<float>(corrected.best_match->similarity));
    request.match_choice(dds::to_msg(corrected.best_match->choice));
  } else {
    request.match_choice(dds::to_msg(core::Choice{}));
  }
  request.deadline_ns(
      dds::wall_clock_ns() +
      static_cast<std::uint64_t>(
          std::chrono::duration_cast<std::chrono::nanoseconds>(config_.deadline).count()));
  request.mode(std::string(to_string(mode_)));
  request.offered_slots(std::vector<int16_t>(offered.begin(), offered.end()));
  std::string reason = context.point == core::DecisionPoint::kAction
                           ? decider_.selectors().explain_action(context.state)
                           : decider_.selectors().explain_dribble_slot(context.state);
  if (reason.size() > 160) reason.resize(160);
  request.reason(reason);
  request.tau(static_cast<float>(decision_config_.tau));
  request.would_reuse(corrected.source == core::DecisionSource::kCorrection);
  SessionTime at;
  at.sim_time_s = static_cast<double>(context.state.time_ns) / 1e9;
  at.session_time_s = at.sim_time_s;
  if (clock_) at = clock_();
  request.trial(at.trial);
  request.sim_time_s(at.sim_time_s);
  request.session_time_s(at.session_time_s);
  return request;
}

void TeacherDecisionMaker::wait_for_answer(std::unique_lock<std::mutex>& lock,
                                           const msg::DecisionRequest& request) {
  const auto deadline = std::chrono::steady_clock::now() + config_.deadline;
  auto done = [&] { return pending_->answered || shut_down_; };
  for (;;) {
    const auto next = std::min(deadline, std::chrono::steady_clock::now() + config_.republish);
    if (answered_.wait_until(lock, next, done) || next >= deadline) return;
    // Still waiting: publish the request again for a station that joined since.
    lock.unlock();
    (void)request_writer_->write(request);
    lock.lock();
  }
}

core::Decision TeacherDecisionMaker::decide(const behavior::DecisionContext& context) {
  const core::Decision corrected =
      decider_.decide(context.point, context.state, corrections_.get());
  if (!should_ask(corrected)) {
    std::lock_guard lock(mutex_);
    ++stats_.not_asked;
    return corrected;
  }
  const core::Choice proposal =
      mode_ == TeacherMode::kDemo ? corrected.hand_coded : corrected.final_choice;
  const auto offered = offered_or_all(context, decision_config_.slot_count);

  const msg::DecisionRequest request = make_request(context, corrected, proposal, offered);

  std::unique_lock lock(mutex_);
  if (shut_down_) {
    return fallback_decision(corrected, "shutting down, teacher not asked");
  }
  if (past_.erase(context.request_id) != 0) {
    // The id must be unique per process (DecisionContext); a reuse means an old
    // answer could pass for the new one, so say so loudly but still ask.
    ++stats_.reused_ids;
    spdlog::warn(
        "robot {}: decision request id {} was used before (ids must be unique per "
        "process); asking anyway",
        robot_id_, context.request_id);
  }
  pending_ = Pending{context.request_id, context.point, offered, false, false, {}, {}};
  ++stats_.requests;
  // pending_ is in place before the write, so an answer that arrives before the wait
  // below is kept (it sets pending_->answered). The write itself is outside the lock:
  // a DDS write can block (a full history, a slow transport), and the feedback
  // callback and stats() must not wait for it. Only the FSM thread calls decide().
  lock.unlock();
  const bool written = request_writer_->write(request);
  lock.lock();
  if (!written) {
    pending_.reset();
    ++stats_.deadline_misses;
    remember(context.request_id, Outcome::kExpired);
    spdlog::error("robot {}: could not publish decision request {}", robot_id_, context.request_id);
    return fallback_decision(corrected, "request could not be published");
  }
  wait_for_answer(lock, request);
  Pending done = std::move(*pending_);
  pending_.reset();
  if (!done.answered) {
    ++stats_.deadline_misses;
    remember(done.request_id, Outcome::kExpired);
    const std::string why =
        shut_down_ ? "shutting down before the teacher answered"
                   : "no teacher answer within " + std::to_string(config_.deadline.count()) + " ms";
    lock.unlock();
    spdlog::warn("robot {} request {} ({}): {}; going on alone", robot_id_, done.request_id,
                 core::to_string(context.point), why);
    return fallback_decision(corrected, why);
  }
  remember(done.request_id, Outcome::kAnswered);
  core::Decision out = corrected;
  out.source = core::DecisionSource::kTeacher;
  if (!done.revise) {
    ++stats_.approvals;
    lock.unlock();
    out.final_choice = proposal;
    out.reason = "teacher " + done.teacher + " approved";
    spdlog::info("robot {} request {}: teacher {} approved {}", robot_id_, done.request_id,
                 done.teacher, core::describe(context.point, proposal));
    // Kept by the store as an approval, never as a correction (docs/store.md,
    // "Approvals"): only the approval veto, beyond the paper, reads it.
    sink_(record_of(context, proposal, done.teacher, core::CorrectionKind::kApproval));
    if (after_revision_) after_revision_();
    if (after_answer_) after_answer_();
    return out;
  }
  ++stats_.revisions;
  lock.unlock();
  out.final_choice = done.revised;
  out.reason = "teacher " + done.teacher + " revised " + core::describe(context.point, proposal) +
               " to " + core::describe(context.point, done.revised);
  spdlog::info("robot {} request {}: {}", robot_id_, done.request_id, out.reason);

  sink_(record_of(context, done.revised, done.teacher, core::CorrectionKind::kCorrection));
  if (after_revision_) after_revision_();
  if (after_answer_) after_answer_();
  return out;
}

core::Correction TeacherDecisionMaker::record_of(const behavior::DecisionContext& context,
                                                 const core::Choice& choice,
                                                 const std::string& teacher,
                                                 core::CorrectionKind kind) const {
  core::Correction record;
  record.point = context.point;
  record.state = context.state;
  record.state.robot_id = robot_id_;
  record.choice = choice;
  record.kind = kind;
  record.author_robot = robot_id_;
  record.teacher = teacher;
  record.created_ns = static_cast<std::int64_t>(dds::wall_clock_ns());
  return record;
}

void TeacherDecisionMaker::on_feedback(const msg::TeacherFeedback& feedback) {
  if (feedback.robot_id() != robot_id_) {
    // Every robot hears every answer; those for other ids are not ours to judge.
    std::lock_guard lock(mutex_);
    ++stats_.foreign_answers;
    spdlog::debug("robot {}: ignored an answer addressed to robot {} (request {})", robot_id_,
                  feedback.robot_id(), feedback.request_id());
    return;
  }
  if (feedback.incarnation() != 0 && feedback.incarnation() != incarnation_) {
    // An answer to an earlier life of this robot (same robot id, maybe the same
    // request id). 0: a station that does not echo it (ours does; others may not).
    std::lock_guard lock(mutex_);
    ++stats_.foreign_answers;
    spdlog::debug("robot {}: ignored an answer for incarnation {:x} (request {})", robot_id_,
                  feedback.incarnation(), feedback.request_id());
    return;
  }
  std::unique_lock lock(mutex_);
  const std::uint64_t id = feedback.request_id();
  const std::string sent_teacher = feedback.teacher_id().to_string();
  const std::string teacher = sent_teacher.empty() ? "unknown" : sent_teacher;
  if (!pending_ || pending_->request_id != id || pending_->answered) {
    if (auto it = past_.find(id); it != past_.end() || (pending_ && pending_->request_id == id)) {
      ++stats_.late_answers;
      spdlog::warn("robot {}: ignored a late answer from teacher {} for request {} ({})", robot_id_,
                   teacher, id,
                   it != past_.end() && it->second == Outcome::kExpired
                       ? "its deadline had passed"
                       : "it was already answered");
    } else {
      ++stats_.rejected_answers;
      spdlog::warn("robot {}: ignored an answer from teacher {} for unknown request {}", robot_id_,
                   teacher, id);
    }
    return;
  }
  auto reject = [&](const std::string& why) {
    ++stats_.rejected_answers;
    spdlog::warn("robot {}: ignored the answer from teacher {} for request {}: {}", robot_id_,
                 teacher, id, why);
  };
  if (teacher.size() > dds::kMaxTeacherIdLength) return reject("teacher id too long");
  if (feedback.verdict() == msg::VERDICT_APPROVE) {
    pending_->answered = true;
    pending_->revise = false;
  } else if (feedback.verdict() == msg::VERDICT_REVISE) {
    if (pending_->point == core::DecisionPoint::kAction &&
        feedback.revised().action() != msg::ACTION_SHOOT &&
        feedback.revised().action() != msg::ACTION_DRIBBLE) {
      return reject("unknown action " +
                    std::to_string(static_cast<int>(feedback.revised().action())));
    }
    auto choice = dds::from_msg(feedback.revised(), pending_->point, decision_config_);
    if (!choice) return reject(choice.error().message);
    if (pending_->point == core::DecisionPoint::kDribbleDirection) {
      const auto& offered = pending_->offered_slots;
      if (std::find(offered.begin(), offered.end(), choice.value().slot) == offered.end()) {
        return reject("slot " + std::to_string(choice.value().slot) + " was not offered");
      }
    }
    pending_->answered = true;
    pending_->revise = true;
    pending_->revised = choice.value();
  } else {
    return reject("unknown verdict " + std::to_string(static_cast<int>(feedback.verdict())));
  }
  pending_->teacher = teacher;
  lock.unlock();
  answered_.notify_all();
}

}  // namespace cdemo::teacher_link
