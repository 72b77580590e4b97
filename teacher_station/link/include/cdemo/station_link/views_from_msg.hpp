#pragma once

#include <cdemo/msg/cdemo.h>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/result.hpp"
#include "cdemo/station/views.hpp"

// Checked conversions from the wire to the station's views: a bad sample is an
// Error naming the robot, the request and the field.
namespace cdemo::station_link {

[[nodiscard]] Result<station::RequestView> request_from_msg(const msg::DecisionRequest& request,
                                                            const core::DecisionConfig& config);
[[nodiscard]] Result<station::RobotView> robot_from_msg(const msg::RobotStatus& status);
[[nodiscard]] Result<station::TruthView> truth_from_msg(const msg::WorldTruth& truth);
[[nodiscard]] Result<station::TrialView> trial_from_msg(const msg::TrialResult& result);
[[nodiscard]] Result<station::FeedbackView> feedback_from_msg(const msg::TeacherFeedback& feedback,
                                                              const core::DecisionConfig& config);
[[nodiscard]] msg::TeacherFeedback feedback_to_msg(const station::Answer& answer,
                                                   const std::string& teacher_id);

}  // namespace cdemo::station_link
