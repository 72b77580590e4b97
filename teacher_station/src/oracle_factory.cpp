#include "oracle_factory.hpp"

#include "cdemo/oracle/oracle_policy.hpp"
#include "cdemo/robot_model/robot_rollout.hpp"

namespace cdemo::station_app {

Result<std::unique_ptr<station::Policy>> make_oracle(const core::DecisionConfig& config,
                                                     const OracleOptions& options) {
  station::OracleConfig oracle;
  oracle.rollouts = options.rollouts;
  oracle.validation_rollouts = options.validation_rollouts;
  oracle.min_gain_s = options.min_gain_s;
  oracle.max_revisions = options.max_revisions;
  oracle.seed = options.seed;
  oracle.own_match_model = options.own_match_model;
  oracle.evaluator.decision = config;
  if (options.confirm_skills != "robot" && options.confirm_skills != "truth") {
    return Error{"--oracle-confirm: expected robot or truth, got '" + options.confirm_skills + "'"};
  }
  try {
    if (options.confirm_skills == "robot") {
      oracle.confirmation_player = std::make_shared<robot_model::RobotRolloutPlayer>(
          config, robot_model::PerceptionErrorModel::measured_defaults());
    }
    return std::unique_ptr<station::Policy>(std::make_unique<station::OraclePolicy>(oracle));
  } catch (const std::exception& error) {
    return Error{error.what()};
  }
}

}  // namespace cdemo::station_app
