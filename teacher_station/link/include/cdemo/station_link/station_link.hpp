#pragma once

#include <cdemo/msg/cdemoPubSubTypes.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/result.hpp"
#include "cdemo/dds/participant.hpp"
#include "cdemo/session/session.hpp"
#include "cdemo/station/views.hpp"
#include "cdemo/store_client/store_client.hpp"
#include "cdemo/util/wait.hpp"

namespace cdemo::station_link {

struct RobotAlive {
  std::uint32_t robot_id = 0;
  bool alive = true;
};
struct Notice {
  bool warning = false;
  std::string text;
};
struct UndoResult {
  std::uint64_t correction_id = 0;
  bool ok = false;
  std::string detail;
};
// A retracted correction given again (a new correction with the same state and choice).
struct RedoResult {
  std::uint64_t old_id = 0;
  bool ok = false;
  std::uint64_t new_id = 0;
  std::string detail;
};
using Event = std::variant<station::RequestView, station::RobotView, RobotAlive, station::TruthView,
                           station::CorrectionView, Notice, UndoResult, RedoResult,
                           station::TrialView, station::FeedbackView>;

// The teacher station's side of DDS. Samples arrive on DDS threads, are validated
// and queued as events; the UI (or the headless loop) drains them when it likes,
// so it never waits on the network. event_fd() is readable while events are queued,
// so that a loop can sleep in poll() beside its other inputs (a terminal, the stop
// signal) and wake when a sample arrives rather than on a timer. Answers go out on the feedback
// topic; undo retracts in the store on a worker thread.
class StationLink {
 public:
  // Throws std::invalid_argument for an empty or too long teacher id or client id 0,
  // std::runtime_error when DDS entities cannot be made.
  StationLink(dds::Participant& participant, const core::DecisionConfig& config,
              std::string teacher_id, std::uint32_t client_id);
  ~StationLink();
  StationLink(const StationLink&) = delete;
  StationLink& operator=(const StationLink&) = delete;

  // Every event queued since the last call, oldest first.
  [[nodiscard]] std::vector<Event> drain();
  // Waits until an event is queued or `timeout` passes; true if one is.
  bool wait(std::chrono::milliseconds timeout);
  // Readable (for poll()) from the time an event is queued until drain() takes it.
  [[nodiscard]] int event_fd() const { return events_ready_.fd(); }

  // Writes the answer from the calling thread. `why` goes into the session file.
  [[nodiscard]] Result<void> send(const station::Answer& answer, const std::string& why = {});
  // Hands the answer to the sender thread; failures come back as a Notice.
  void send_async(const station::Answer& answer);
  // Retracts the correction in the store on the worker thread; an UndoResult follows.
  void undo_async(std::uint64_t correction_id);
  // Stores `correction` again as a new correction from this teacher; a RedoResult follows.
  void redo_async(const station::CorrectionView& correction);

  // Handles requests on the DDS thread as they arrive, before any queue: for
  // headless policies that answer at once, it saves a thread hand-off per request.
  // Returning false queues the request as usual. Set it before requests flow. Setting
  // another (or an empty one) waits until no DDS thread is inside the previous one, so
  // its captures may be destroyed once this returns; never call it from the handler.
  using RequestHandler = std::function<bool(const station::RequestView&)>;
  void set_request_handler(RequestHandler handler);

  // Records the session into `writer` (docs/formats.md, "Session file"): each request
  // once, each world truth and trial result as it arrives, each answer once as it is
  // sent. Set before samples flow.
  void record_session(std::shared_ptr<session::Writer> writer);

  [[nodiscard]] station::StoreView store() const;
  [[nodiscard]] const std::string& teacher_id() const { return teacher_id_; }

 private:
  void push(Event event);
  // Runs the request handler outside the lock; false if there is none or it declined.
  bool call_request_handler(const station::RequestView& request);
  void on_status_liveliness(const eprosima::fastdds::dds::LivelinessChangedStatus& status);
  void worker_loop();
  void make_event_readers(dds::Participant& participant);
  void redo(const station::CorrectionView& correction);

  [[nodiscard]] std::shared_ptr<session::Writer> session_writer();
  void record_request(const station::RequestView& request);
  void record_answer(const station::Answer& answer, const std::string& why);

  core::DecisionConfig config_;
  std::string teacher_id_;

  // The session file and what it needs to write an answer: each recorded request's
  // point, proposal and arrival (the newest 8,192 requests).
  struct Asked {
    core::DecisionPoint point = core::DecisionPoint::kAction;
    core::Choice proposal;
    std::uint64_t received_ns = 0;
    bool answered = false;
  };
  std::shared_ptr<session::Writer> session_;
  std::mutex session_mutex_;
  std::map<std::pair<std::uint32_t, std::uint64_t>, Asked> asked_;
  std::deque<std::pair<std::uint32_t, std::uint64_t>> asked_order_;

  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Event> events_;
  util::Wakeup events_ready_;  // set exactly while events_ is not empty
  RequestHandler request_handler_;
  int handler_calls_ = 0;  // DDS threads inside a copy of a request handler
  std::condition_variable handler_idle_;
  // Which robot each status writer speaks for, to name the one whose liveliness lapsed.
  std::vector<std::pair<eprosima::fastrtps::rtps::InstanceHandle_t, std::uint32_t>> writers_;

  std::mutex work_mutex_;
  std::condition_variable work_changed_;
  std::deque<std::variant<station::Answer, std::uint64_t, station::CorrectionView>> work_;
  bool stopping_ = false;

  std::unique_ptr<store_client::StoreClient> store_client_;
  std::unique_ptr<store_client::StoreStatusMonitor> store_status_;
  std::unique_ptr<dds::Writer<msg::TeacherFeedbackPubSubType>> feedback_writer_;
  std::unique_ptr<dds::Reader<msg::DecisionRequestPubSubType>> request_reader_;
  std::unique_ptr<dds::Reader<msg::RobotStatusPubSubType>> status_reader_;
  std::unique_ptr<dds::Reader<msg::WorldTruthPubSubType>> truth_reader_;
  std::unique_ptr<store_client::LiveCorrectionSet> corrections_;
  std::unique_ptr<dds::Reader<msg::TeacherFeedbackPubSubType>> feedback_reader_;
  std::unique_ptr<dds::Reader<msg::TrialResultPubSubType>> trial_reader_;
  std::thread worker_;
};

}  // namespace cdemo::station_link
