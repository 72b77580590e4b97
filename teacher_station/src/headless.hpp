#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <vector>

#include "cdemo/station/policy.hpp"
#include "cdemo/station_link/station_link.hpp"

namespace cdemo::station_app {

// What woke the headless loop: it sleeps in poll() until an event, a stop or the next
// timeout it has (a request's wait for its truth, the summary line), never on a tick.
struct HeadlessStats {
  std::atomic<std::uint64_t> wakeups{0};        // returns from the wait, for any reason
  std::atomic<std::uint64_t> timer_wakeups{0};  // of them, a timeout with nothing readable
};

struct HeadlessOptions {
  // How long a policy that wants the ground truth waits for it after the request.
  std::chrono::milliseconds truth_wait{500};
  // Stop after this many answers (0: run until SIGINT/SIGTERM).
  std::uint64_t max_answers = 0;
  // Stop answering (but keep running) after this many answers (0: never), to test
  // robots whose teacher disappears in the middle of a session.
  std::uint64_t silent_after = 0;
  // A summary line this often.
  std::chrono::seconds summary_interval{10};
  // Counted here when not null (tests; the summary line counts them anyway).
  HeadlessStats* stats = nullptr;
  // The canonical order (docs/algorithms.md, "Reproducible by construction"): with
  // these robots listed, their requests are answered one at a time in (session time,
  // robot id) order, and only once every listed robot waits for an answer or has
  // finished its trials, so the answers (and a stateful teacher's memory) do not
  // depend on timing. Empty: each request is answered as it arrives.
  std::vector<std::uint32_t> canonical_robots;
  // In the canonical order, how long the chosen request waits for its world truth
  // (the truth is published just before the request; under load it may come late).
  std::chrono::milliseconds canonical_truth_wait{120000};
};

// Answers every request with `policy` until stopped; returns the exit code.
int run_headless(station_link::StationLink& link, station::Policy& policy,
                 const HeadlessOptions& options);

}  // namespace cdemo::station_app
