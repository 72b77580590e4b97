#include "trace_writer.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <utility>

#include "cdemo/geometry/pose2.hpp"

namespace cdemo::agent {
namespace {

using json = nlohmann::ordered_json;

// Four decimals: a tenth of a millimetre, a tenth of a milliradian; the trace is read by
// people and scripts, not fed back.
double rounded(double value) { return std::round(value * 1e4) / 1e4; }

json xy(const geometry::Vec2& v) { return json::array({rounded(v.x()), rounded(v.y())}); }
json pose(const geometry::Pose2& p) {
  return json::array({rounded(p.x), rounded(p.y), rounded(p.heading)});
}

json sightings_to_json(const std::vector<behavior::BallSighting>& sightings) {
  json out = json::array();
  for (const auto& s : sightings) {
    json one = {{"camera", s.camera == hardware::CameraId::kTop ? "top" : "bottom"},
                {"pan", rounded(s.pan)},
                {"tilt", rounded(s.tilt)},
                {"seen", s.seen}};
    if (s.seen) {
      one["distance"] = rounded(s.distance);
      one["bearing"] = rounded(s.bearing);
      one["clipped"] = s.clipped;
      one["fused"] = s.fused;
    }
    out.push_back(std::move(one));
  }
  return out;
}

json step_to_json(const behavior::StepTrace& t, const sim::WorldState& world) {
  json line = {{"type", "step"},
               {"trial", t.trial},
               {"step", t.step},
               {"t0", rounded(t.start_s)},
               {"t1", rounded(t.end_s)},
               {"state", t.state},
               {"next", t.next_state},
               {"transition", t.transition},
               {"head", json::array({rounded(t.head_pan), rounded(t.head_tilt)})}};
  if (!t.action.empty()) line["action"] = t.action;
  if (!t.search_rung.empty()) line["search"] = t.search_rung;
  if (!t.sightings.empty()) line["looks"] = sightings_to_json(t.sightings);
  if (t.ball) {
    line["ball_estimate"] = xy(t.ball->position);
    line["ball_sd"] = rounded(t.ball->max_sd());
  }
  if (t.search_hint) line["search_hint"] = xy(*t.search_hint);
  if (t.pose_estimate) line["pose_estimate"] = pose(*t.pose_estimate);
  if (t.decided) {
    line["decision"] = {{"point", t.decision_point},
                        {"choice", t.choice},
                        {"source", t.decision_source},
                        {"reason", t.decision_reason}};
  }
  if (t.kicked) line["kick"] = t.kick;
  if (t.foul) line["foul"] = true;
  // The truth beside the belief: the ball in the field and in the robot's frame.
  line["truth"] = {{"pose", pose(world.attacker)},
                   {"ball", xy(world.ball)},
                   {"ball_robot", xy(geometry::to_local(world.attacker, world.ball))}};
  return line;
}

}  // namespace

Result<TraceKeep> parse_trace_keep(const std::string& text) {
  if (text == "all") return TraceKeep::kAll;
  if (text == "failed") return TraceKeep::kFailed;
  return Error{"--trace-keep must be all or failed, got '" + text + "'"};
}

TraceWriter::TraceWriter(std::string path, TraceKeep keep)
    : path_(std::move(path)), keep_(keep), out_(std::make_unique<util::OutputFile>()) {}

Result<TraceWriter> TraceWriter::open(const std::string& path, TraceKeep keep) {
  TraceWriter writer(path, keep);
  if (auto opened = writer.out_->open(path); !opened) {
    return Error{"--trace: " + opened.error().message};
  }
  return writer;
}

Result<void> TraceWriter::commit() { return out_->commit(); }

void TraceWriter::on_step(const behavior::DribblingFsm& fsm, const sim::WorldState& world) {
  pending_.push_back(step_to_json(fsm.last_step(), world).dump());
}

Result<void> TraceWriter::end_trial(const TrialRecord& record, const std::string& scenario,
                                    const std::string& mode) {
  const bool keep = keep_ == TraceKeep::kAll || record.outcome != sim::Outcome::kGoal;
  std::string text;
  if (keep) {
    for (const auto& line : pending_) {
      text += line;
      text += '\n';
    }
    json end = {{"type", "trial"},
                {"scenario", scenario},
                {"mode", mode},
                {"trial", record.trial},
                {"seed", record.seed},
                {"outcome", std::string(sim::to_string(record.outcome))},
                {"time_s", rounded(record.time_s)},
                {"decisions", record.decisions},
                {"kicks", record.kicks},
                {"fouls", record.fouls},
                {"steps", pending_.size()}};
    if (!record.stuck_cause.empty()) end["cause"] = record.stuck_cause;
    text += end.dump();
    text += '\n';
    ++trials_written_;
  }
  pending_.clear();
  if (text.empty()) return {};
  if (auto written = out_->write(text); !written) {
    return Error{"--trace: " + written.error().message};
  }
  return {};
}

}  // namespace cdemo::agent
