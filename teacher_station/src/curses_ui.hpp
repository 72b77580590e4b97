#pragma once

#include "cdemo/station/station_model.hpp"
#include "cdemo/station_link/station_link.hpp"

namespace cdemo::station_app {

// The interactive station on the terminal (ncurses). Returns the exit code. The
// terminal is restored on return, on SIGINT/SIGTERM (through util::StopSignal,
// which must exist before this is called) and on crash signals.
int run_curses(station_link::StationLink& link, station::StationModel& model, double max_range_m);

}  // namespace cdemo::station_app
