#include "cdemo/sweep/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "cdemo/agent/trial_runner.hpp"
#include "cdemo/behavior/decision_maker.hpp"

namespace cdemo::sweep {
namespace {

// "stuck: no ball seen for 212 s" -> "stuck: no ball seen for N s", so that causes group.
std::string cause_kind(const std::string& cause) {
  std::string out;
  bool in_number = false;
  for (char c : cause) {
    if (std::isdigit(static_cast<unsigned char>(c)) != 0) {
      if (!in_number) out += 'N';
      in_number = true;
    } else {
      in_number = false;
      out += c;
    }
  }
  return out;
}

LayoutResult play_layout(const sim::Scenario& scenario, const SweepConfig& config,
                         const SweepStop& stop) {
  LayoutResult result;
  result.scenario = scenario;
  behavior::HandCodedDecisionMaker decisions{core::DecisionConfig{}};
  agent::TrialRunner runner(scenario, agent::RunnerConfig{}, decisions);
  for (int t = 0; t < config.trials && !(stop && stop()); ++t) {
    SweepTrial trial;
    trial.trial = config.first_trial + static_cast<std::uint32_t>(t);
    bool decided = false;
    const auto on_step = [&](const behavior::DribblingFsm& fsm, const sim::WorldState&) {
      if (!decided && !fsm.decisions().empty()) {
        decided = true;
        trial.first_decision_s = fsm.decisions().front().sim_time_s;
      }
    };
    const bool quick = config.stop_at_first_decision;
    const auto record = runner.run_trial(
        trial.trial, on_step, [&] { return (quick && decided) || (stop && stop()); },
        quick ? config.first_decision_s : 0.0);
    trial.outcome = record.outcome;
    trial.time_s = record.time_s;
    trial.decisions = record.decisions;
    trial.kicks = record.kicks;
    trial.stuck_cause = record.stuck_cause;
    result.trials.push_back(trial);
  }
  return result;
}

}  // namespace

void SweepConfig::validate() const {
  if (trials < 1 || trials > 100000) throw std::invalid_argument("trials must be in [1, 100000]");
  if (!std::isfinite(first_decision_s) || first_decision_s <= 0.0) {
    throw std::invalid_argument("first_decision_s must be positive seconds");
  }
  if (jobs < 1 || jobs > 64) throw std::invalid_argument("jobs must be in [1, 64]");
}

int LayoutResult::without_first_decision(double within_s) const {
  return static_cast<int>(std::count_if(trials.begin(), trials.end(), [within_s](const auto& t) {
    return t.first_decision_s < 0.0 || t.first_decision_s > within_s;
  }));
}

int LayoutResult::timeouts() const {
  return static_cast<int>(std::count_if(trials.begin(), trials.end(), [](const auto& t) {
    return t.outcome == sim::Outcome::kTimeout && !t.stuck_cause.empty();
  }));
}

int LayoutResult::stuck() const {
  return static_cast<int>(std::count_if(trials.begin(), trials.end(), [](const auto& t) {
    return t.stuck_cause.rfind("stuck:", 0) == 0;
  }));
}

int LayoutResult::goals() const {
  return static_cast<int>(std::count_if(trials.begin(), trials.end(), [](const auto& t) {
    return t.outcome == sim::Outcome::kGoal;
  }));
}

double LayoutResult::badness(double within_s) const {
  return 1000.0 * without_first_decision(within_s) + 100.0 * stuck() + 10.0 * timeouts() - goals();
}

std::vector<LayoutResult> play_layouts(const std::vector<sim::Scenario>& layouts,
                                       const SweepConfig& config, const SweepProgress& progress,
                                       const SweepStop& stop) {
  config.validate();
  std::vector<LayoutResult> results(layouts.size());
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  std::exception_ptr failure;
  const auto worker = [&] {
    try {
      for (std::size_t i = next++; i < layouts.size() && !(stop && stop()); i = next++) {
        results[i] = play_layout(layouts[i], config, stop);
        const std::size_t finished = ++done;
        if (progress) {
          const std::lock_guard lock(progress_mutex);
          progress(finished, layouts.size());
        }
      }
    } catch (...) {
      const std::lock_guard lock(progress_mutex);
      if (!failure) failure = std::current_exception();
      next = layouts.size();
    }
  };
  std::vector<std::thread> threads;
  const int jobs =
      std::min<int>(config.jobs, static_cast<int>(std::max<std::size_t>(1, layouts.size())));
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
  // A stopped sweep keeps only the layouts it finished.
  if (stop && stop()) {
    std::vector<LayoutResult> finished;
    for (auto& r : results) {
      if (!r.trials.empty() && static_cast<int>(r.trials.size()) == config.trials) {
        finished.push_back(std::move(r));
      }
    }
    return finished;
  }
  return results;
}

std::vector<const LayoutResult*> worst_first(const std::vector<LayoutResult>& results,
                                             double within_s) {
  std::vector<const LayoutResult*> order;
  for (const auto& r : results) order.push_back(&r);
  std::stable_sort(order.begin(), order.end(), [within_s](const auto* a, const auto* b) {
    return a->badness(within_s) > b->badness(within_s);
  });
  return order;
}

SweepSummary summarize(const std::vector<LayoutResult>& results, double within_s) {
  SweepSummary s;
  std::map<std::string, int> causes;
  for (const auto& r : results) {
    ++s.layouts;
    s.trials += static_cast<int>(r.trials.size());
    s.without_first_decision += r.without_first_decision(within_s);
    s.timeouts += r.timeouts();
    s.stuck += r.stuck();
    s.goals += r.goals();
    for (const auto& t : r.trials) {
      if (!t.stuck_cause.empty()) ++causes[cause_kind(t.stuck_cause)];
    }
  }
  s.causes.assign(causes.begin(), causes.end());
  std::sort(s.causes.begin(), s.causes.end(),
            [](const auto& a, const auto& b) { return a.second > b.second; });
  return s;
}

std::string format_report(const std::vector<LayoutResult>& results, const SweepConfig& config,
                          std::size_t worst) {
  const auto s = summarize(results, config.first_decision_s);
  const auto pct = [&s](int n) { return s.trials == 0 ? 0.0 : 100.0 * n / s.trials; };
  std::string out =
      fmt::format("{} layouts x {} trials = {} trials\n", s.layouts, config.trials, s.trials);
  out += fmt::format("  first decision within {:.0f} s: {} of {} ({:.1f}%)\n",
                     config.first_decision_s, s.trials - s.without_first_decision, s.trials,
                     pct(s.trials - s.without_first_decision));
  if (!config.stop_at_first_decision) {
    out += fmt::format("  goals {} ({:.1f}%), timeouts {} ({:.1f}%), stuck {} ({:.1f}%)\n", s.goals,
                       pct(s.goals), s.timeouts, pct(s.timeouts), s.stuck, pct(s.stuck));
  }
  std::vector<double> firsts;
  for (const auto& r : results) {
    for (const auto& t : r.trials) {
      if (t.first_decision_s >= 0.0) firsts.push_back(t.first_decision_s);
    }
  }
  if (!firsts.empty()) {
    std::sort(firsts.begin(), firsts.end());
    const auto at = [&firsts](double q) {
      return firsts[static_cast<std::size_t>(q * static_cast<double>(firsts.size() - 1) + 0.5)];
    };
    out +=
        fmt::format("  first decision at (s): median {:.0f}, p90 {:.0f}, p99 {:.0f}, max {:.0f}\n",
                    at(0.5), at(0.9), at(0.99), firsts.back());
  }
  for (const auto& [cause, count] : s.causes) out += fmt::format("  {:>5}  {}\n", count, cause);
  const auto order = worst_first(results, config.first_decision_s);
  out += fmt::format("worst layouts:\n{:<28} {:>8} {:>6} {:>8} {:>5}  first cause\n", "layout",
                     "no-dec", "stuck", "timeout", "goals");
  for (std::size_t i = 0; i < std::min(worst, order.size()); ++i) {
    const auto& r = *order[i];
    std::string cause;
    for (const auto& t : r.trials) {
      if (!t.stuck_cause.empty()) {
        cause = t.stuck_cause;
        break;
      }
    }
    out += fmt::format("{:<28} {:>8} {:>6} {:>8} {:>5}  {}\n", r.scenario.name,
                       r.without_first_decision(config.first_decision_s), r.stuck(), r.timeouts(),
                       r.goals(), cause);
  }
  return out;
}

}  // namespace cdemo::sweep
