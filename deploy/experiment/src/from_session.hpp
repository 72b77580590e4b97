#pragma once

#include <string>
#include <vector>

#include "cdemo/experiment/experiment.hpp"

namespace cdemo::experiment {

// --from-session: the corrections a recorded session taught, put into a fresh database
// (through `corrections_store import`, in the session's answer order, so the
// ids are those the session's store gave them in the reproducible demonstration).
// Throws std::runtime_error naming the file and what is wrong.
struct SessionTaught {
  std::size_t corrections = 0;
  std::size_t trials = 0;    // the session's demonstration trials
  double simulated_s = 0.0;  // and their simulated time
};
// `engine`: the store's engine as corrections_store options (--db FILE, or the etcd
// backend's options); a SQLite `db` must not exist yet.
SessionTaught load_session_corrections(const ExperimentOptions& o,
                                       const std::vector<std::string>& engine,
                                       const std::string& db, const std::string& results);

// The approvals of the session at `session_path` as a corrections file at `out`
// (robot_agent --approvals); returns how many. Throws std::runtime_error.
std::size_t write_session_approvals(const ExperimentOptions& o, const std::string& session_path,
                                    const std::string& out);

}  // namespace cdemo::experiment
