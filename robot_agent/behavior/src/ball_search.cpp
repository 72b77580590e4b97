#include "cdemo/behavior/ball_search.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>

#include "cdemo/geometry/field.hpp"
#include "cdemo/vision/camera.hpp"

namespace cdemo::behavior {
namespace {

void require_in(double value, double lo, double hi, const char* field) {
  if (!std::isfinite(value) || value < lo || value > hi) {
    throw std::invalid_argument(std::string("BallSearchConfig.") + field + " must be in [" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                                std::to_string(value));
  }
}

std::string fixed2(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", value);
  return text;
}

}  // namespace

void BallSearchConfig::validate() const {
  if (pans.empty()) throw std::invalid_argument("BallSearchConfig.pans must not be empty");
  if (tilts.empty()) throw std::invalid_argument("BallSearchConfig.tilts must not be empty");
  for (double pan : pans) require_in(pan, -vision::kHeadYawLimit, vision::kHeadYawLimit, "pans");
  for (double tilt : tilts) {
    require_in(tilt, vision::kHeadPitchMin, vision::kHeadPitchMax, "tilts");
  }
  require_in(turn_rad, -6.3, 6.3, "turn_rad");
  if (std::abs(turn_rad) < 0.1) {
    throw std::invalid_argument("BallSearchConfig.turn_rad must turn at least 0.1 rad");
  }
  if (turns_per_spot < 0 || turns_per_spot > 16) {
    throw std::invalid_argument("BallSearchConfig.turns_per_spot must be in [0, 16]");
  }
  require_in(vantage_radius_m, 0.3, 3.0, "vantage_radius_m");
  require_in(side_step_m, 0.1, 3.0, "side_step_m");
  require_in(after_turn_max_pan, 0.0, vision::kHeadYawLimit, "after_turn_max_pan");
  for (const auto& spot : field_spots) {
    require_in(spot.x(), -5.0, 5.0, "field_spots");
    require_in(spot.y(), -5.0, 5.0, "field_spots");
  }
}

BallSearch::BallSearch(BallSearchConfig config) : config_(std::move(config)) { config_.validate(); }

void BallSearch::reset() {
  hint_.reset();
  found();
  spots_ = 0;
  circled_ = 0;
  blind_spots_ = 0;
}

void BallSearch::found() {
  turns_here_ = 0;
  sweeps_ = 0;
}

void BallSearch::set_hint(const geometry::Vec2& ball) {
  if (!std::isfinite(ball.x()) || !std::isfinite(ball.y())) return;
  hint_ = ball;
  circled_ = 0;
}

void BallSearch::moved(const geometry::Pose2& odometry) {
  if (hint_) hint_ = geometry::to_local(odometry, *hint_);
}

SearchSweep BallSearch::next_sweep() const {
  SearchSweep sweep;
  sweep.tilts = config_.tilts;
  std::vector<double> pans = config_.pans;
  std::sort(pans.begin(), pans.end());
  // Start nearest the hint's bearing (ahead without one), sweep out to that side's end,
  // then the other side from the middle out: the head never crosses back more than once.
  const double bearing = hint_ && hint_->norm() > 1e-6 ? std::atan2(hint_->y(), hint_->x()) : 0.0;
  std::size_t start = 0;
  for (std::size_t i = 1; i < pans.size(); ++i) {
    if (std::abs(geometry::normalize_angle(pans[i] - bearing)) <
        std::abs(geometry::normalize_angle(pans[start] - bearing))) {
      start = i;
    }
  }
  // After a half turn only the sector that was behind is new: the pans near the middle.
  if (turns_here_ > 0) {
    std::vector<double> middle;
    for (double pan : pans) {
      if (std::abs(pan) <= config_.after_turn_max_pan + 1e-9) middle.push_back(pan);
    }
    if (!middle.empty()) pans = middle;
    start = 0;
    for (std::size_t i = 1; i < pans.size(); ++i) {
      if (std::abs(pans[i] - bearing) < std::abs(pans[start] - bearing)) start = i;
    }
  }
  const bool left_first = bearing >= 0.0;
  if (left_first) {
    for (std::size_t i = start; i < pans.size(); ++i) sweep.pans.push_back(pans[i]);
    for (std::size_t i = start; i-- > 0;) sweep.pans.push_back(pans[i]);
  } else {
    for (std::size_t i = start + 1; i-- > 0;) sweep.pans.push_back(pans[i]);
    for (std::size_t i = start + 1; i < pans.size(); ++i) sweep.pans.push_back(pans[i]);
  }
  return sweep;
}

SearchMove BallSearch::after_miss(const geometry::Pose2& pose) {
  ++sweeps_;
  if (turns_here_ < config_.turns_per_spot) {
    ++turns_here_;
    SearchMove turn;
    turn.kind = SearchMove::Kind::kTurn;
    turn.turn_rad = config_.turn_rad;
    turn.description = "turn " + fixed2(config_.turn_rad) + " rad";
    return turn;
  }
  turns_here_ = 0;
  return next_spot(pose);
}

SearchMove BallSearch::next_spot(const geometry::Pose2& pose) {
  ++spots_;
  SearchMove move;
  move.kind = SearchMove::Kind::kWalk;
  // Four spots round the believed ball without seeing it: the belief is stale.
  if (hint_ && circled_ >= 4) {
    hint_.reset();
    circled_ = 0;
  }
  if (hint_) {
    ++circled_;
    // A quarter of the way round the believed ball from where the robot stands, facing it.
    const geometry::Vec2 from_ball = -*hint_;
    const double angle = std::atan2(from_ball.y(), from_ball.x()) + std::numbers::pi / 2.0;
    const geometry::Vec2 spot = *hint_ + config_.vantage_radius_m * geometry::unit_vector(angle);
    const geometry::Vec2 to_ball = *hint_ - spot;
    move.walk_to = geometry::Pose2{spot.x(), spot.y(), std::atan2(to_ball.y(), to_ball.x())};
    move.description = "circle the last believed ball (spot " + std::to_string(circled_) + ")";
    return move;
  }
  const int k = blind_spots_++;
  if (k < 2) {
    // Left first, then twice as far right; a step that would leave the field (by the
    // robot's own pose estimate) goes the other way.
    double step = k == 0 ? config_.side_step_m : -2.0 * config_.side_step_m;
    const geometry::FieldGeometry field;
    const auto inside = [&](double y) {
      const geometry::Vec2 target = geometry::to_parent(pose, geometry::Vec2(0.0, y));
      return std::abs(target.x()) <= field.half_length() - 0.2 &&
             std::abs(target.y()) <= field.half_width() - 0.2;
    };
    if (!inside(step) && inside(-step)) step = -step;
    move.walk_to = geometry::Pose2{0.0, step, 0.0};
    move.description =
        std::string(step > 0.0 ? "step left " : "step right ") + fixed2(std::abs(step)) + " m";
    return move;
  }
  if (config_.field_spots.empty()) {
    move.kind = SearchMove::Kind::kTurn;
    move.turn_rad = config_.turn_rad;
    move.description = "turn " + fixed2(config_.turn_rad) + " rad (no field spots)";
    return move;
  }
  // A field spot, facing the opponent goal, as the robot's own pose estimate places it.
  const auto index = static_cast<std::size_t>(k - 2) % config_.field_spots.size();
  const geometry::Vec2& spot = config_.field_spots[index];
  const geometry::Vec2 local = geometry::to_local(pose, spot);
  move.walk_to = geometry::Pose2{local.x(), local.y(), geometry::normalize_angle(-pose.heading)};
  move.description = "walk to the field spot (" + fixed2(spot.x()) + ", " + fixed2(spot.y()) + ")";
  return move;
}

std::string_view BallSearch::rung() const {
  if (sweeps_ == 0) return "first sweep";
  if (turns_here_ > 0) return "after turning";
  return "new spot";
}

}  // namespace cdemo::behavior
