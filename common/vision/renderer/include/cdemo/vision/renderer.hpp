#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "cdemo/sim/field.hpp"
#include "cdemo/sim/world_state.hpp"
#include "cdemo/vision/camera.hpp"
#include "cdemo/vision/colour.hpp"

namespace cdemo::vision {

// Colours of the 2010 SPL world under neutral light. The free-space detector's default
// thresholds are tuned to these; change both together.
struct Palette {
  Bgr carpet{45, 150, 50};
  Bgr line{235, 235, 235};
  Bgr floor{70, 95, 125};  // brownish hall floor beyond the carpet
  Bgr wall{105, 115, 120};
  Bgr yellow_goal{20, 210, 230};
  Bgr sky_blue_goal{235, 200, 110};
  Bgr net{140, 140, 140};
  Bgr ball{0, 110, 250};
  Bgr robot_white{230, 230, 230};
  Bgr robot_grey{110, 110, 110};
  Bgr pink_band{180, 100, 255};
  Bgr blue_band{200, 90, 30};
};

struct RendererConfig {
  Palette palette;
  double texture_resolution_m = 0.01;  // top-down field texture, metres per texel
  double brightness = 1.0;             // gain on every colour
  double brightness_jitter = 0.0;      // per frame, gain *= 1 + U(-jitter, jitter)
  double noise_sigma = 0.0;            // per-channel Gaussian pixel noise, grey levels; 0 = off
  std::uint64_t seed = 1;              // for the noise and the jitter
  bool opponent_goal_yellow = true;    // the +x goal is yellow, the -x goal sky-blue
  // Nao proportions beyond RobotBody (which gives height, width and the waist band).
  double leg_depth_m = 0.16;  // foot length: the front of the feet is where free space ends
  double torso_depth_m = 0.20;
  double head_size_m = 0.13;

  // Throws core::ConfigError naming the first invalid key.
  void validate() const;
};

// The simulated camera: draws what the Nao top camera sees of a sim::WorldState into a
// 640x480 BGR image. The ground comes from a top-down texture sampled along each image
// row (with no camera roll the ground point is affine in the column along a row); goals,
// the ball and the defenders are filled convex polygons, far to near. The attacker
// itself is not drawn. Not thread-safe: one renderer per thread.
class Renderer {
 public:
  // Throws core::ConfigError for an invalid config.
  explicit Renderer(const CameraModel& camera, RendererConfig config = {});

  // Renders into `out`, reusing its buffer when it already is height x width CV_8UC3.
  // The texture is rebuilt only when world.field changes.
  void render(const sim::WorldState& world, const CameraPose& pose, cv::Mat& out);
  // Camera from world.attacker, world.head_pan and world.head_tilt.
  void render(const sim::WorldState& world, cv::Mat& out);

  [[nodiscard]] const CameraModel& camera() const { return camera_; }
  [[nodiscard]] const RendererConfig& config() const { return config_; }

 private:
  enum class Paint : std::uint8_t {
    kFloor,
    kCarpet,
    kLine,
    kWall,
    kYellow,
    kSkyBlue,
    kNet,
    kBall,
    kWhite,
    kGrey,
    kPink,
    kBlue,
    kCount
  };
  struct Box {
    Eigen::Vector2d centre;
    double heading;
    double half_depth;  // along the heading
    double half_width;
    double z0;
    double z1;
  };
  struct Drawable {
    double distance2;
    int kind;  // 0 defender, 1 ball, 2 goal
    int index;
  };

  void build_texture(const sim::FieldGeometry& field);
  void update_palette();
  void draw_ground(const CameraPose& pose, cv::Mat& out) const;
  void draw_defender(const sim::Defender& defender, const sim::RobotBody& body,
                     const CameraPose& pose, cv::Mat& out) const;
  void draw_goal(const sim::FieldGeometry& field, double side, const CameraPose& pose,
                 cv::Mat& out) const;
  void draw_ball(const Eigen::Vector2d& ball, const CameraPose& pose, cv::Mat& out) const;
  void draw_box(const Box& box, Paint paint, const CameraPose& pose, cv::Mat& out) const;
  // Clips a planar world polygon to the near plane and the guard band, then fills it.
  void fill_world_polygon(const Eigen::Vector3d* corners, int count, const Bgr& colour,
                          const CameraPose& pose, cv::Mat& out) const;
  void add_noise(cv::Mat& out);

  CameraModel camera_;
  RendererConfig config_;
  sim::FieldGeometry field_;
  bool have_texture_ = false;
  std::vector<std::uint8_t> texture_;  // Paint per texel, row 0 at +y
  int texture_width_ = 0;
  int texture_height_ = 0;
  double texture_x0_ = 0.0;  // field x of the texture's left edge
  double texture_y1_ = 0.0;  // field y of the texture's top edge
  std::array<Bgr, static_cast<std::size_t>(Paint::kCount)> base_colours_{};
  std::array<Bgr, static_cast<std::size_t>(Paint::kCount)> colours_{};
  std::vector<std::int8_t> noise_;
  std::vector<Drawable> drawables_;
  std::mt19937_64 rng_;
};

}  // namespace cdemo::vision
