#pragma once

#include <cdemo/msg/cdemo.h>

#include <cstdint>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/outcome.hpp"
#include "cdemo/core/result.hpp"
#include "cdemo/core/types.hpp"

// Conversions between the DDS types and the decision core's types. Everything read
// from the wire is validated here: a bad sample gets an Error, never a crash.
namespace cdemo::dds {

[[nodiscard]] msg::DecisionPoint to_msg(core::DecisionPoint point);
[[nodiscard]] Result<core::DecisionPoint> from_msg(msg::DecisionPoint point);

// A correction or an approval; an unknown wire value gets an Error.
[[nodiscard]] msg::CorrectionKind to_msg(core::CorrectionKind kind);
[[nodiscard]] Result<core::CorrectionKind> from_msg(msg::CorrectionKind kind);

// The action enumeration; an unknown wire value gets an Error.
// A trial's end on cdemo/trial_result; kNone (still running) goes as a timeout.
[[nodiscard]] msg::TrialOutcome to_msg(core::Outcome outcome);
[[nodiscard]] Result<core::Outcome> from_msg(msg::TrialOutcome outcome);

[[nodiscard]] msg::Action to_msg(core::Action action);
[[nodiscard]] Result<core::Action> from_msg(msg::Action action);

[[nodiscard]] msg::DecisionChoice to_msg(const core::Choice& choice);
// Checks the choice against the decision point: a known action, or a slot in range.
[[nodiscard]] Result<core::Choice> from_msg(const msg::DecisionChoice& choice,
                                            core::DecisionPoint point,
                                            const core::DecisionConfig& config);

[[nodiscard]] msg::ObservedState to_msg(const core::ObservedState& state);
[[nodiscard]] Result<core::ObservedState> from_msg(const msg::ObservedState& state,
                                                   const core::DecisionConfig& config);

[[nodiscard]] msg::Correction to_msg(const core::Correction& correction);
[[nodiscard]] Result<core::Correction> from_msg(const msg::Correction& correction,
                                                const core::DecisionConfig& config);

// Upper bounds of the IDL strings, checked before anything is stored or sent.
inline constexpr std::size_t kMaxTeacherIdLength = 64;
inline constexpr std::size_t kMaxModeLength = 16;
inline constexpr std::size_t kMaxReasonLength = 256;
// Upper bounds of the IDL sequences. The generated code does not check them when it
// decodes, so every converter from the wire does.
inline constexpr std::size_t kMaxSlots = 32;         // ObservedState.slot_dist, goal_flags
inline constexpr std::size_t kMaxOfferedSlots = 32;  // DecisionRequest.offered_slots
inline constexpr std::size_t kMaxDefenders = 8;      // WorldTruth.defender_x, defender_y
inline constexpr std::size_t kMaxConflicts = 32;     // CorrectionReply.conflicts

// Nanoseconds on the system clock, the time base of deadlines across hosts.
[[nodiscard]] std::uint64_t wall_clock_ns();

}  // namespace cdemo::dds
