#pragma once

#include <chrono>

#include "cdemo/station/station_model.hpp"
#include "cdemo/station_link/station_link.hpp"

namespace cdemo::station_app {

// The interactive station on the terminal (ncurses). Returns the exit code. The
// terminal is restored on return, on SIGINT/SIGTERM (through util::StopSignal,
// which must exist before this is called) and on crash signals.
//
// The loop sleeps in poll() on the terminal, the link's events and the stop signal, so
// a key or a request is handled the moment it comes. It also redraws on a timer, for
// what changes with time alone (the countdown of a pending request every 100 ms, the
// store's reachability, a resized terminal): every `idle_redraw` while nothing is
// pending.
int run_curses(station_link::StationLink& link, station::StationModel& model, double max_range_m,
               std::chrono::milliseconds idle_redraw);

}  // namespace cdemo::station_app
