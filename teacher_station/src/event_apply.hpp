#pragma once

#include <cstdint>

#include "cdemo/station/station_model.hpp"
#include "cdemo/station_link/station_link.hpp"

namespace cdemo::station_app {

// Feeds one DDS event into the model (the UI thread's side of the queue).
void apply_event(station::StationModel& model, const station_link::Event& event,
                 std::uint64_t now_ns);

}  // namespace cdemo::station_app
