#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "cdemo/dds/participant.hpp"

namespace cdemo::agent {

// What decides at the decision points (README, "A short tour").
enum class AgentMode {
  kHandCoded,  // "ha": Algorithms 1 and 2
  kCorrected,  // "ha+cd": the reuse rule over the corrections
  kDemo,       // "demo": the teacher approves or revises every decision
  kAsk,        // "ask": the teacher is asked where no correction is confident
};
[[nodiscard]] std::string_view to_string(AgentMode mode);
// "ha", "ha+cd", "demo", "ask"; nullopt for anything else.
[[nodiscard]] std::optional<AgentMode> parse_agent_mode(std::string_view text);
[[nodiscard]] bool asks_teacher(AgentMode mode);

// Everything robot_agent can be told. Defaults run the hand-coded selectors on one
// scenario with no DDS.
struct AgentOptions {
  std::string scenario_path;
  std::uint32_t trials = 5;
  std::uint32_t first_trial = 0;  // trial index of the first trial (seeds follow it)
  // > 0: a session bounded in simulated time (the paper's 30-minute demonstration):
  // trials run until their simulated times add up to this, the last one cut short at
  // the budget; `trials` is then the most that may run.
  double time_budget_s = 0.0;
  double min_trial_s = 20.0;  // with a budget: no trial starts with less time left
  AgentMode mode = AgentMode::kHandCoded;
  std::uint32_t robot_id = 1;
  dds::DdsOptions dds;
  std::string decision_config_path;  // YAML, docs/formats.md
  std::string corrections_path;      // ha+cd offline: a corrections file instead of the store
  // ha+cd, beyond the paper: the teacher's approvals (a corrections file whose choices
  // are the approved ones); a correction then fires only where it is closer than every
  // approval of another choice (the approval veto, docs/algorithms.md).
  std::string approvals_path;
  // ha+cd, beyond the paper: the approval veto with the approvals kept beside the
  // corrections, the store's (caught up and followed like its corrections) or, with
  // --corrections, that file's approval entries (docs/store.md, "Approvals").
  bool approval_veto = false;
  std::string cache_path;  // local cache of the live set ("" = none)
  // Durable outbox of submissions; "" = the default (default_outbox_path), unless
  // no_outbox (memory only).
  std::string outbox_path;
  bool no_outbox = false;
  int deadline_ms = 60000;  // demo/ask: how long to wait for the teacher (a person)
  std::string demo_fallback = "hand-coded";
  std::string ask_fallback = "corrected";
  double ask_band = 0.05;
  int wait_store_ms = 5000;    // ha+cd/ask: wait this long for the live set to catch up
  int wait_teacher_ms = 5000;  // demo/ask: wait this long for a teacher to appear
  bool json = false;
  std::string plot_path;           // "" = results/<scenario>_<mode>_robot<id>.png
  std::string results_path;        // also write the JSON results here
  std::string decisions_path;      // JSON Lines of every decision (replay tool input)
  std::string trace_path;          // JSON Lines, one per FSM step (docs/formats.md, "Trace")
  std::string trace_keep = "all";  // all | failed: which trials the trace keeps
  bool no_plot = false;
  std::size_t plot_trials = 10;  // trials drawn in the picture (Fig. 7 draws 5)
  bool publish_results = false;  // also publish every trial on cdemo/trial_result
  // demo/ask: after each revision, wait until the store has committed it before going
  // on, so that the store numbers corrections in the order the teacher gave them (the
  // reproducible demonstration, docs/algorithms.md).
  bool await_store = false;
  bool progress = true;
  std::string log_level = "info";

  // Throws std::invalid_argument naming the option.
  void validate() const;
  [[nodiscard]] bool needs_dds() const;
};

// The outbox a robot uses when --outbox is not given (issue 26: without one, a demo
// robot run by hand lost its unacknowledged corrections at exit): beside the cache
// when there is one, else in $STATE_DIRECTORY (systemd's StateDirectory=), else in
// $XDG_STATE_HOME/cdemo or ~/.local/state/cdemo; named robot<id>_outbox.jsonl, or
// robot<id>_d<domain>_outbox.jsonl outside a cache's folder (robots of two domains on
// one host keep theirs apart). "" only with no_outbox or no home at all.
[[nodiscard]] std::string default_outbox_path(const AgentOptions& options);

// Runs the trials and prints the results; returns the process exit status.
[[nodiscard]] int run_agent(const AgentOptions& options);

}  // namespace cdemo::agent
