#include "cdemo/station_link/station_link.hpp"

#include <spdlog/spdlog.h>

#include <stdexcept>
#include <utility>

#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/identity.hpp"
#include "cdemo/dds/topics.hpp"
#include "cdemo/station_link/views_from_msg.hpp"

namespace cdemo::station_link {

StationLink::StationLink(dds::Participant& participant, const core::DecisionConfig& config,
                         std::string teacher_id, std::uint32_t client_id)
    : config_(config), teacher_id_(std::move(teacher_id)) {
  if (teacher_id_.empty()) throw std::invalid_argument("teacher id is empty");
  if (teacher_id_.size() > dds::kMaxTeacherIdLength) {
    throw std::invalid_argument("teacher id longer than " +
                                std::to_string(dds::kMaxTeacherIdLength));
  }
  store_client_ = std::make_unique<store_client::StoreClient>(participant, client_id, config);
  store_status_ = std::make_unique<store_client::StoreStatusMonitor>(participant);
  feedback_writer_ = std::make_unique<dds::Writer<msg::TeacherFeedbackPubSubType>>(
      participant, dds::kTeacherFeedbackTopic, dds::kCommandWriterProfile);
  request_reader_ = std::make_unique<dds::Reader<msg::DecisionRequestPubSubType>>(
      participant, dds::kDecisionRequestTopic, dds::kCommandReaderProfile,
      [this](const msg::DecisionRequest& sample, const auto&) {
        auto request = request_from_msg(sample, config_);
        if (!request) {
          spdlog::warn("ignored {}", request.error().message);
          push(Notice{true, "ignored " + request.error().message});
          return;
        }
        record_request(request.value());
        if (call_request_handler(request.value())) return;
        push(std::move(request).value());
      });
  status_reader_ = std::make_unique<dds::Reader<msg::RobotStatusPubSubType>>(
      participant, dds::kRobotStatusTopic, dds::kStatusReaderProfile,
      [this](const msg::RobotStatus& sample, const eprosima::fastdds::dds::SampleInfo& info) {
        auto view = robot_from_msg(sample);
        if (!view) {
          spdlog::warn("ignored {}", view.error().message);
          return;
        }
        {
          std::lock_guard lock(mutex_);
          bool known = false;
          for (auto& [handle, robot] : writers_) {
            if (handle == info.publication_handle) {
              robot = sample.robot_id();
              known = true;
            }
          }
          if (!known) writers_.emplace_back(info.publication_handle, sample.robot_id());
        }
        push(std::move(view).value());
      },
      [this](const eprosima::fastdds::dds::LivelinessChangedStatus& status) {
        on_status_liveliness(status);
      });
  truth_reader_ = std::make_unique<dds::Reader<msg::WorldTruthPubSubType>>(
      participant, dds::kWorldTruthTopic, dds::kCommandReaderProfile,
      [this](const msg::WorldTruth& sample, const auto&) {
        auto truth = truth_from_msg(sample);
        if (!truth) {
          spdlog::warn("ignored {}", truth.error().message);
          push(Notice{true, "ignored " + truth.error().message});
          return;
        }
        if (auto writer = session_writer()) {
          const auto& t = truth.value();
          writer->truth(session::Truth{
              t.robot_id, t.request_id, t.scenario, t.attacker_x, t.attacker_y, t.attacker_heading,
              t.ball_x, t.ball_y, t.defender_x, t.defender_y, t.elapsed_s, t.time_limit_s, t.seed});
        }
        push(std::move(truth).value());
      });
  make_event_readers(participant);
  worker_ = std::thread([this] { worker_loop(); });
}

// Corrections (every teacher's: a match is shown beside the current state), the
// answers of other stations, and trial results.
void StationLink::make_event_readers(dds::Participant& participant) {
  // The store's stream keeps no history (docs/topics.md): a live set catches up with
  // the store, which is also how a restarted station gets its teacher's history back.
  corrections_ = std::make_unique<store_client::LiveCorrectionSet>(
      participant, dds::random_client_id(), config_, "");
  const auto to_view = [](const core::Correction& c) {
    return station::CorrectionView{c.id,           c.revision, c.point,   c.choice,
                                   c.author_robot, c.live,     c.teacher, c.state};
  };
  // The hook first, then what the set already holds: a version applied in between
  // arrives twice, and the model keeps the newest of each id.
  corrections_->on_change([this, to_view](const core::Correction& c) { push(to_view(c)); });
  for (const auto& c : corrections_->snapshot()) push(to_view(c));
  const auto own_writer = feedback_writer_->raw()->guid();
  feedback_reader_ = std::make_unique<dds::Reader<msg::TeacherFeedbackPubSubType>>(
      participant, dds::kTeacherFeedbackTopic, dds::kCommandReaderProfile,
      [this, own_writer](const msg::TeacherFeedback& sample,
                         const eprosima::fastdds::dds::SampleInfo& info) {
        if (info.sample_identity.writer_guid() == own_writer) return;  // our own answer
        auto seen = feedback_from_msg(sample, config_);
        if (!seen) {
          spdlog::warn("ignored {}", seen.error().message);
          return;
        }
        push(std::move(seen).value());
      });
  trial_reader_ = std::make_unique<dds::Reader<msg::TrialResultPubSubType>>(
      participant, dds::kTrialResultTopic, dds::kCommandReaderProfile,
      [this](const msg::TrialResult& sample, const auto&) {
        auto trial = trial_from_msg(sample);
        if (!trial) {
          spdlog::warn("ignored {}", trial.error().message);
          return;
        }
        if (auto writer = session_writer()) {
          const auto& t = trial.value();
          writer->trial(
              session::Trial{t.robot_id, t.trial, t.scenario, t.outcome, t.time_s, t.fouls});
        }
        push(std::move(trial).value());
      });
}

void StationLink::record_session(std::shared_ptr<session::Writer> writer) {
  std::lock_guard lock(session_mutex_);
  session_ = std::move(writer);
}

std::shared_ptr<session::Writer> StationLink::session_writer() {
  std::lock_guard lock(session_mutex_);
  return session_;
}

void StationLink::record_request(const station::RequestView& request) {
  auto writer = session_writer();
  if (!writer) return;
  const auto key = std::make_pair(request.robot_id, request.request_id);
  {
    // Robots publish a waiting request again every second: record it once.
    std::lock_guard lock(session_mutex_);
    if (!asked_.emplace(key, Asked{request.point, request.proposal, request.received_ns, false})
             .second) {
      return;
    }
    asked_order_.push_back(key);
    if (asked_order_.size() > 8192) {
      asked_.erase(asked_order_.front());
      asked_order_.pop_front();
    }
  }
  session::Request r;
  r.robot = request.robot_id;
  r.request_id = request.request_id;
  r.trial = request.trial;
  r.sim_time_s = request.sim_time_s;
  r.session_time_s = request.session_time_s;
  r.point = request.point;
  r.state = request.state;
  r.proposal = request.proposal;
  r.reason = request.reason;
  r.match = request.match;
  r.tau = request.tau;
  r.would_reuse = request.would_reuse;
  r.mode = request.mode;
  r.offered_slots = request.offered_slots;
  r.received_ns = request.received_ns;
  writer->request(r);
}

void StationLink::record_answer(const station::Answer& answer, const std::string& why) {
  auto writer = session_writer();
  if (!writer) return;
  Asked asked;
  {
    std::lock_guard lock(session_mutex_);
    auto it = asked_.find(std::make_pair(answer.robot_id, answer.request_id));
    if (it == asked_.end() || it->second.answered) return;  // unknown, or sent again
    it->second.answered = true;
    asked = it->second;
  }
  const std::uint64_t now = dds::wall_clock_ns();
  session::Answer a;
  a.robot = answer.robot_id;
  a.request_id = answer.request_id;
  a.point = asked.point;
  a.revise = answer.revise;
  a.choice = answer.revise ? answer.revised : asked.proposal;
  a.teacher = teacher_id_;
  a.answered_ns = now;
  a.taken_s = now > asked.received_ns ? static_cast<double>(now - asked.received_ns) / 1e9 : 0.0;
  a.why = why;
  writer->answer(a);
}

StationLink::~StationLink() {
  {
    std::lock_guard lock(work_mutex_);
    stopping_ = true;
  }
  work_changed_.notify_all();
  if (worker_.joinable()) worker_.join();
  // Readers first: their callbacks push into the queues above.
  trial_reader_.reset();
  feedback_reader_.reset();
  corrections_.reset();
  truth_reader_.reset();
  status_reader_.reset();
  request_reader_.reset();
  feedback_writer_.reset();
  store_status_.reset();
  store_client_.reset();
}

void StationLink::push(Event event) {
  {
    std::lock_guard lock(mutex_);
    // The first queued event makes the eventfd readable; drain() clears it, both under
    // the lock, so it is readable exactly while there is something to drain.
    if (events_.empty()) events_ready_.notify();
    events_.push_back(std::move(event));
  }
  changed_.notify_all();
}

void StationLink::on_status_liveliness(
    const eprosima::fastdds::dds::LivelinessChangedStatus& status) {
  std::uint32_t robot = 0;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [handle, id] : writers_) {
      if (handle == status.last_publication_handle) robot = id;
    }
  }
  if (robot == 0) return;  // a writer that never sent a status names no robot
  if (status.alive_count_change < 0 || status.not_alive_count_change > 0) {
    push(RobotAlive{robot, false});
  } else if (status.alive_count_change > 0) {
    push(RobotAlive{robot, true});
  }
}

void StationLink::set_request_handler(RequestHandler handler) {
  RequestHandler previous;
  std::unique_lock lock(mutex_);
  previous = std::exchange(request_handler_, std::move(handler));
  // The caller may destroy what the old handler uses as soon as this returns, so wait
  // until no DDS thread is still inside a copy of it.
  handler_idle_.wait(lock, [&] { return handler_calls_ == 0; });
}

bool StationLink::call_request_handler(const station::RequestView& request) {
  RequestHandler handler;
  {
    std::lock_guard lock(mutex_);
    if (!request_handler_) return false;
    handler = request_handler_;
    ++handler_calls_;
  }
  struct Leave {
    StationLink& link;
    ~Leave() {
      {
        std::lock_guard lock(link.mutex_);
        --link.handler_calls_;
      }
      link.handler_idle_.notify_all();
    }
  } leave{*this};
  return handler(request);
}

std::vector<Event> StationLink::drain() {
  std::lock_guard lock(mutex_);
  std::vector<Event> out;
  out.swap(events_);
  if (!out.empty()) events_ready_.clear();
  return out;
}

bool StationLink::wait(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] { return !events_.empty(); });
}

Result<void> StationLink::send(const station::Answer& answer, const std::string& why) {
  if (!feedback_writer_->write(feedback_to_msg(answer, teacher_id_))) {
    return Error{"could not write the answer for R" + std::to_string(answer.robot_id) + " #" +
                 std::to_string(answer.request_id)};
  }
  record_answer(answer, why);
  return ok_result();
}

void StationLink::send_async(const station::Answer& answer) {
  {
    std::lock_guard lock(work_mutex_);
    work_.emplace_back(answer);
  }
  work_changed_.notify_all();
}

void StationLink::undo_async(std::uint64_t correction_id) {
  {
    std::lock_guard lock(work_mutex_);
    work_.emplace_back(correction_id);
  }
  work_changed_.notify_all();
}

void StationLink::redo_async(const station::CorrectionView& correction) {
  {
    std::lock_guard lock(work_mutex_);
    work_.emplace_back(correction);
  }
  work_changed_.notify_all();
}

namespace {

// What the teacher is told of a retract or redo.
std::string describe(const store_client::SubmitOutcome& outcome) {
  if (outcome.accepted()) return "at revision " + std::to_string(outcome.revision);
  return std::string(store_client::to_string(outcome.status)) +
         (outcome.reason.empty() ? "" : ": " + outcome.reason);
}

}  // namespace

void StationLink::redo(const station::CorrectionView& correction) {
  const auto outcome =
      store_client_->add(correction.point, correction.state, correction.choice,
                         correction.author_robot, teacher_id_, std::chrono::seconds(3));
  push(RedoResult{correction.id, outcome.accepted(), outcome.correction_id, describe(outcome)});
}

station::StoreView StationLink::store() const {
  station::StoreView out;
  out.reachable = store_status_->reachable();
  out.seen = out.reachable || store_status_->incarnations() > 0;
  out.revision = store_status_->revision();
  out.live_count = store_status_->live_count();
  out.health = store_status_->health();
  out.engine = store_status_->engine();
  out.location = store_status_->location();
  out.quorum = store_status_->quorum();
  out.gateway = store_status_->gateway();
  return out;
}

void StationLink::worker_loop() {
  for (;;) {
    std::variant<station::Answer, std::uint64_t, station::CorrectionView> job;
    {
      std::unique_lock lock(work_mutex_);
      work_changed_.wait(lock, [&] { return stopping_ || !work_.empty(); });
      if (stopping_) return;
      job = work_.front();
      work_.pop_front();
    }
    if (const auto* answer = std::get_if<station::Answer>(&job)) {
      if (auto sent = send(*answer); !sent) push(Notice{true, sent.error().message});
      continue;
    }
    if (const auto* again = std::get_if<station::CorrectionView>(&job)) {
      redo(*again);
      continue;
    }
    const std::uint64_t id = std::get<std::uint64_t>(job);
    const auto outcome = store_client_->retract(id, teacher_id_, std::chrono::seconds(3));
    push(UndoResult{id, outcome.accepted(), describe(outcome)});
  }
}

}  // namespace cdemo::station_link
