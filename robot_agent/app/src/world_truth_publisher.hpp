#pragma once

#include <cdemo/msg/cdemoPubSubTypes.h>

#include <cstdint>
#include <memory>
#include <string>

#include "cdemo/core/result.hpp"
#include "cdemo/dds/participant.hpp"
#include "cdemo/sim/world_state.hpp"

namespace cdemo::agent {

// The simulator's ground truth at a decision point, published by the simulated
// hardware backend as a motion-capture system would. The oracle teacher reads it
// and matches it to the DecisionRequest by (robot_id, request_id). Real robots
// never publish it.
class WorldTruthPublisher {
 public:
  static constexpr std::size_t kMaxDefenders = 8;  // the IDL bound

  // Throws std::runtime_error when the writer cannot be made.
  explicit WorldTruthPublisher(dds::Participant& participant);
  ~WorldTruthPublisher();
  WorldTruthPublisher(const WorldTruthPublisher&) = delete;
  WorldTruthPublisher& operator=(const WorldTruthPublisher&) = delete;

  [[nodiscard]] Result<void> publish(std::uint32_t robot_id, std::uint64_t request_id,
                                     const sim::WorldState& world, const std::string& scenario,
                                     double time_limit_s, std::uint64_t seed);
  // Readers matched (each teacher station has one): a truth written before its reader
  // matched is lost, and the oracle then answers that decision without it.
  [[nodiscard]] int matched() const { return writer_->matched(); }

 private:
  std::unique_ptr<dds::Writer<msg::WorldTruthPubSubType>> writer_;
};

// The message form, for tests and tools.
[[nodiscard]] Result<msg::WorldTruth> make_world_truth(std::uint32_t robot_id,
                                                       std::uint64_t request_id,
                                                       const sim::WorldState& world,
                                                       const std::string& scenario,
                                                       double time_limit_s, std::uint64_t seed);

}  // namespace cdemo::agent
