#pragma once

#include <string>
#include <vector>

#include "cdemo/experiment/experiment.hpp"

namespace cdemo::experiment {

// --from-session: the corrections a recorded session taught and its approvals (their own
// kind, docs/store.md "Approvals"), put into a fresh database
// at `db` (through `corrections_store import`, in the session's answer order, so the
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

}  // namespace cdemo::experiment
