#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cdemo/agent/trial_runner.hpp"
#include "cdemo/behavior/dribbling_fsm.hpp"
#include "cdemo/core/result.hpp"
#include "cdemo/sim/world_state.hpp"
#include "cdemo/util/output_file.hpp"

namespace cdemo::agent {

// Which trials `--trace` keeps.
enum class TraceKeep { kAll, kFailed };

// `robot_agent --trace FILE`: one JSON line per FSM step with what the robot knew and the
// simulator's truth beside it, then one line per trial with its outcome and, for a
// timeout, its cause (docs/formats.md, "Trace"). A trial's lines are held until it ends,
// so that --trace-keep failed writes only the trials that did not score. The file follows
// the output rules (util/output_file.hpp): never a database or its side files, replaced
// atomically at commit().
class TraceWriter {
 public:
  // Opens (truncates) `path`; the error names the file.
  [[nodiscard]] static Result<TraceWriter> open(const std::string& path, TraceKeep keep);

  void on_step(const behavior::DribblingFsm& fsm, const sim::WorldState& world);
  // Writes the trial's lines (when kept) and its closing line; the error names the file.
  [[nodiscard]] Result<void> end_trial(const TrialRecord& record, const std::string& scenario,
                                       const std::string& mode);
  // The trace reaches its path (fsync, rename); the error names the file.
  [[nodiscard]] Result<void> commit();
  [[nodiscard]] int trials_written() const { return trials_written_; }

 private:
  TraceWriter(std::string path, TraceKeep keep);

  std::string path_;
  TraceKeep keep_;
  std::unique_ptr<util::OutputFile> out_;
  std::vector<std::string> pending_;
  int trials_written_ = 0;
};

[[nodiscard]] Result<TraceKeep> parse_trace_keep(const std::string& text);

}  // namespace cdemo::agent
