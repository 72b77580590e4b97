#include "event_apply.hpp"

#include <type_traits>

namespace cdemo::station_app {

void apply_event(station::StationModel& model, const station_link::Event& event,
                 std::uint64_t now_ns) {
  std::visit(
      [&](const auto& e) {
        using T = std::decay_t<decltype(e)>;
        if constexpr (std::is_same_v<T, station::RequestView>) {
          (void)model.add_request(e, now_ns);
        } else if constexpr (std::is_same_v<T, station::RobotView>) {
          model.update_robot(e);
        } else if constexpr (std::is_same_v<T, station_link::RobotAlive>) {
          model.set_robot_alive(e.robot_id, e.alive);
        } else if constexpr (std::is_same_v<T, station::CorrectionView>) {
          model.update_correction(e);
        } else if constexpr (std::is_same_v<T, station_link::Notice>) {
          model.log(e.text, now_ns, e.warning);
        } else if constexpr (std::is_same_v<T, station_link::UndoResult>) {
          model.undo_finished(e.correction_id, e.ok, e.detail, now_ns);
        } else if constexpr (std::is_same_v<T, station_link::RedoResult>) {
          model.redo_finished(e.old_id, e.ok, e.new_id, e.detail, now_ns);
        } else if constexpr (std::is_same_v<T, station::TrialView>) {
          model.add_trial(e, now_ns);
        } else if constexpr (std::is_same_v<T, station::FeedbackView>) {
          model.answer_seen(e, now_ns);
        } else if constexpr (std::is_same_v<T, station::TruthView>) {
          // The screen shows what the robot saw, not the ground truth.
        }
      },
      event);
}

}  // namespace cdemo::station_app
