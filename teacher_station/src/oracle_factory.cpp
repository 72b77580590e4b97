#include "oracle_factory.hpp"

namespace cdemo::station_app {

Result<std::unique_ptr<station::Policy>> make_oracle(const core::DecisionConfig& /*config*/,
                                                     const OracleOptions& /*options*/) {
  return Error{"the oracle needs the simulator's rollout API, not built in yet"};
}

}  // namespace cdemo::station_app
