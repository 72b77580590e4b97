#include "world_truth_publisher.hpp"

#include <cmath>

#include "cdemo/dds/topics.hpp"

namespace cdemo::agent {

Result<msg::WorldTruth> make_world_truth(std::uint32_t robot_id, std::uint64_t request_id,
                                         const sim::WorldState& world, const std::string& scenario,
                                         double time_limit_s, std::uint64_t seed) {
  if (world.defenders.size() > WorldTruthPublisher::kMaxDefenders) {
    return Error{"world truth: " + std::to_string(world.defenders.size()) + " defenders, at most " +
                 std::to_string(WorldTruthPublisher::kMaxDefenders)};
  }
  if (scenario.size() > 64) return Error{"world truth: scenario name longer than 64"};
  if (!std::isfinite(time_limit_s) || time_limit_s < 0.0) {
    return Error{"world truth: time_limit_s must be finite and >= 0"};
  }
  msg::WorldTruth out;
  out.robot_id(robot_id);
  out.request_id(request_id);
  out.scenario(scenario);
  out.attacker_x(static_cast<float>(world.attacker.x));
  out.attacker_y(static_cast<float>(world.attacker.y));
  out.attacker_heading(static_cast<float>(world.attacker.heading));
  out.ball_x(static_cast<float>(world.ball.x()));
  out.ball_y(static_cast<float>(world.ball.y()));
  std::vector<float> xs;
  std::vector<float> ys;
  for (const auto& defender : world.defenders) {
    xs.push_back(static_cast<float>(defender.position.x()));
    ys.push_back(static_cast<float>(defender.position.y()));
  }
  out.defender_x(xs);
  out.defender_y(ys);
  out.elapsed_s(static_cast<float>(world.time_s));
  out.time_limit_s(static_cast<float>(time_limit_s));
  out.seed(seed);
  return out;
}

WorldTruthPublisher::WorldTruthPublisher(dds::Participant& participant)
    : writer_(std::make_unique<dds::Writer<msg::WorldTruthPubSubType>>(
          participant, dds::kWorldTruthTopic, dds::kCommandWriterProfile)) {}

WorldTruthPublisher::~WorldTruthPublisher() = default;

Result<void> WorldTruthPublisher::publish(std::uint32_t robot_id, std::uint64_t request_id,
                                          const sim::WorldState& world, const std::string& scenario,
                                          double time_limit_s, std::uint64_t seed) {
  auto truth = make_world_truth(robot_id, request_id, world, scenario, time_limit_s, seed);
  if (!truth) return truth.error();
  if (!writer_->write(truth.value())) {
    return Error{"world truth: write failed for robot " + std::to_string(robot_id)};
  }
  return ok_result();
}

}  // namespace cdemo::agent
