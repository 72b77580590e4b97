#pragma once

#include <cdemo/msg/cdemoPubSubTypes.h>

#include <cstdint>
#include <memory>
#include <string>

#include "cdemo/core/result.hpp"
#include "cdemo/core/reuse.hpp"
#include "cdemo/dds/participant.hpp"
#include "cdemo/geometry/pose2.hpp"

namespace cdemo::teacher_link {

// What a robot tells its teacher about itself.
struct RobotStatusInfo {
  std::uint32_t robot_id = 0;
  std::string mode;  // ha, ha+cd, demo, ask
  std::string fsm_state;
  geometry::Pose2 pose;  // the robot's own estimate
  bool ball_seen = false;
  geometry::Vec2 ball = geometry::Vec2::Zero();
  std::string last_decision;  // e.g. "shoot", "slot 7"
  std::string last_decider;   // hand-coded, correction, teacher, deadline
  std::uint64_t corrections_revision = 0;
  std::uint32_t live_corrections = 0;
  std::uint32_t trial = 0;
  std::uint32_t deadline_misses = 0;
  std::uint32_t pending_corrections = 0;  // revisions the store has not acknowledged
  bool store_reachable = false;
  // This run's tallies (RobotStatus in the IDL says what each is).
  std::uint32_t trials_ended = 0;
  std::uint32_t goals = 0;
  std::uint32_t fouls = 0;
  std::uint32_t trial_fouls = 0;
  std::string last_outcome;
  float last_time_s = 0.0F;
};

// Fills last_decision and last_decider from a decision.
void record_decision(RobotStatusInfo& status, const core::Decision& decision);

// Publishes RobotStatus on the status profile (transient-local, 3 s liveliness), so
// a teacher station that joins late sees every robot and notices one that stops.
class RobotStatusPublisher {
 public:
  // Throws std::runtime_error when the writer cannot be made.
  explicit RobotStatusPublisher(dds::Participant& participant);
  ~RobotStatusPublisher();
  RobotStatusPublisher(const RobotStatusPublisher&) = delete;
  RobotStatusPublisher& operator=(const RobotStatusPublisher&) = delete;

  // Strings longer than the IDL bounds are cut; an id of 0 is an error.
  [[nodiscard]] Result<void> publish(const RobotStatusInfo& status);

 private:
  std::unique_ptr<dds::Writer<msg::RobotStatusPubSubType>> writer_;
};

}  // namespace cdemo::teacher_link
