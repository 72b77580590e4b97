#include "oracle_factory.hpp"

#include "cdemo/oracle/oracle_policy.hpp"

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
  try {
    return std::unique_ptr<station::Policy>(std::make_unique<station::OraclePolicy>(oracle));
  } catch (const std::exception& error) {
    return Error{error.what()};
  }
}

}  // namespace cdemo::station_app
