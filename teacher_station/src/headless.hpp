#pragma once

#include <chrono>
#include <cstdint>

#include "cdemo/station/policy.hpp"
#include "cdemo/station_link/station_link.hpp"

namespace cdemo::station_app {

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
};

// Answers every request with `policy` until stopped; returns the exit code.
int run_headless(station_link::StationLink& link, station::Policy& policy,
                 const HeadlessOptions& options);

}  // namespace cdemo::station_app
