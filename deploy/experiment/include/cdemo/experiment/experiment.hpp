#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace cdemo::experiment {

// The paper's experiment (Section V) end to end: a store, a demonstration session
// with a teacher, then HA and HA+CD evaluations of every case, each robot its own
// process, everything over DDS.
struct ExperimentOptions {
  std::vector<std::string> cases = {"scenarios/case1.yaml", "scenarios/case2.yaml",
                                    "scenarios/case3.yaml"};
  // "paper": a demonstration session bounded like the paper's (Section V): about 30
  // minutes of simulated trial time over all cases, shared equally, and a teacher
  // with a budget of corrections. "fixed": demo_trials trials per case, no budget.
  std::string protocol = "paper";
  double demo_budget_s = 1800.0;          // paper: simulated demonstration time, all cases
  int max_corrections = 100;              // paper: the teacher's budget (0: none)
  std::uint32_t demo_trials = 40;         // fixed: per case; paper: the most per case
  std::uint32_t eval_trials = 100;        // per case and configuration
  std::uint32_t table_rows = 5;           // Table I shows this many trials per cell, as the paper
  std::uint32_t first_eval_trial = 1000;  // evaluation seeds differ from the demo's
  // Also evaluate the best reuse rule beyond the paper (docs/algorithms.md).
  bool beyond = true;
  // Also evaluate the approval veto (HA+CD+AV): the session's approvals as evidence.
  bool approval_veto = false;
  // How the demo robots ask the teacher (docs/algorithms.md, "Ask mode in the paper's
  // protocol"): "demo" at every decision point (the paper), "ask" only where the stored
  // corrections are not decisive, "both": a demo-mode session, then an ask-mode one
  // with its own store, each evaluated (HA+CD and HA+CD ask) beside the same HA.
  std::string demo_mode = "demo";
  // A decision config (YAML) for every robot and the teacher; "" = the paper's values.
  std::string decision_config;
  std::string teacher = "oracle";  // oracle | tui | external | approve-all
  // The person's name under tui/external: on their answers and corrections.
  std::string teacher_name;  // "" = $USER, else "teacher"
  int oracle_rollouts = 40;
  int oracle_validation_rollouts = 160;
  // What confirms the oracle's corrections: "robot" (the robot's own FSM on the measured
  // perception error model) or "truth" (the simulator's truth-based skills).
  std::string oracle_confirm = "robot";
  double oracle_min_gain_s = 10.0;
  std::string data_dir = "data/experiment";
  // The store's engine: "sqlite" (data_dir/corrections.db) or "etcd": the cluster at
  // etcd_endpoints (comma-separated), or, when that is empty, a cluster of etcd_members
  // it starts on loopback with its data under data_dir/etcd (docs/store.md).
  std::string store_backend = "sqlite";
  std::string etcd_endpoints;
  int etcd_members = 3;
  std::string etcd_prefix = "/cdemo/experiment/";
  std::string results_dir;  // "" = results/<date-time>
  bool reuse_db = false;
  int jobs = 2;        // robot processes evaluated at once
  int domain_id = -1;  // -1: chosen from the process id
  // The DDS partition of every process of the run; "" = one drawn for this run, so that
  // two runs that draw the same domain stay apart.
  std::string partition;
  int deadline_ms = 0;  // 0: 5000 for scripted teachers, 120000 for a person
  std::string bin_dir;  // where the programs are; "" = the build tree this binary is in
  std::string log_level = "info";
  bool progress = true;
  // canonical: a scripted teacher answers the demo robots one at a time in (session
  // time, robot) order and each robot waits for the store to commit a revision, so the
  // same command, code and seeds give the same corrections whatever the load
  // (docs/algorithms.md, "Reproducible by construction"). arrival: as they come.
  std::string answer_order = "canonical";
  // The session file ("" = <results>/session.jsonl; docs/formats.md "Session file").
  std::string session_path;
  // Evaluate what this recorded session taught, without a teacher or demonstration.
  std::string from_session;
  // This run's command line, for experiment.json.
  std::vector<std::string> command_line;

  void validate() const;  // throws std::invalid_argument naming the option
  [[nodiscard]] std::string person_name() const;
  [[nodiscard]] bool paper_protocol() const { return protocol == "paper"; }
  // The scripted teachers answer in the canonical order; a person cannot be made to.
  [[nodiscard]] bool canonical_order() const {
    return answer_order == "canonical" && (teacher == "oracle" || teacher == "approve-all");
  }
};

// The beyond-paper configuration HA+CD+FM: the decision config of --config (the
// paper's when empty) with foul memory on. Throws std::runtime_error for a bad file.
[[nodiscard]] std::string beyond_paper_yaml(const std::string& decision_config_path);

// Returns the process exit status.
[[nodiscard]] int run_experiment(const ExperimentOptions& options);

}  // namespace cdemo::experiment
