#include "cdemo/plot/trajectory_plot.hpp"

#include <png.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <opencv2/imgproc.hpp>

namespace cdemo::plot {
namespace {

constexpr double kPixelsPerMetre = 110.0;
constexpr int kHeader = 40;
constexpr int kFooterLine = 18;

const std::array<cv::Scalar, 10> kTrialColours = {
    cv::Scalar(40, 40, 220),  cv::Scalar(220, 90, 30),  cv::Scalar(30, 160, 240),
    cv::Scalar(200, 40, 200), cv::Scalar(20, 20, 20),   cv::Scalar(240, 200, 40),
    cv::Scalar(60, 200, 60),  cv::Scalar(130, 60, 160), cv::Scalar(0, 120, 200),
    cv::Scalar(150, 150, 150)};

struct Canvas {
  double half_x;
  double half_y;
  int width;
  int height;
  cv::Point to_px(const sim::Vec2& p) const {
    return {static_cast<int>(std::lround((p.x() + half_x) * kPixelsPerMetre)),
            kHeader + static_cast<int>(std::lround((half_y - p.y()) * kPixelsPerMetre))};
  }
  int len(double metres) const { return static_cast<int>(std::lround(metres * kPixelsPerMetre)); }
};

// Dashes continue across the points of a rolled path, so short steps still show gaps.
void dashed_polyline(cv::Mat& img, const std::vector<cv::Point>& points, const cv::Scalar& colour,
                     int thickness) {
  constexpr double kDash = 9.0;
  double phase = 0.0;  // distance into the current dash/gap pair
  for (std::size_t i = 1; i < points.size(); ++i) {
    const cv::Point2d a = points[i - 1];
    const cv::Point2d b = points[i];
    const double length = std::hypot(b.x - a.x, b.y - a.y);
    double done = 0.0;
    while (done < length) {
      const double in_pair = std::fmod(phase, 2 * kDash);
      const bool drawing = in_pair < kDash;
      const double step = std::min(length - done, (drawing ? kDash : 2 * kDash) - in_pair);
      if (drawing) {
        const cv::Point2d p0 = a + (b - a) * (done / length);
        const cv::Point2d p1 = a + (b - a) * ((done + step) / length);
        cv::line(img, p0, p1, colour, thickness, cv::LINE_AA);
      }
      done += step;
      phase += step;
    }
  }
}

void draw_field(cv::Mat& img, const Canvas& c, const sim::FieldGeometry& f) {
  const cv::Scalar white(255, 255, 255);
  const int lw = std::max(1, c.len(f.line_width));
  const double hl = f.half_length();
  const double hw = f.half_width();
  cv::rectangle(img, c.to_px({-hl, hw}), c.to_px({hl, -hw}), white, lw);
  cv::line(img, c.to_px({0, hw}), c.to_px({0, -hw}), white, lw);
  cv::circle(img, c.to_px({0, 0}), c.len(f.centre_circle_diameter / 2), white, lw, cv::LINE_AA);
  for (double side : {-1.0, 1.0}) {
    const double x = side * hl;
    const double inner = x - side * f.penalty_box_depth;
    cv::rectangle(img, c.to_px({x, f.penalty_box_width / 2}),
                  c.to_px({inner, -f.penalty_box_width / 2}), white, lw);
    const double mark = x - side * f.penalty_mark_distance;
    cv::circle(img, c.to_px({mark, 0}), std::max(2, c.len(f.penalty_mark_size / 2)), white, -1);
    // 2010 colours: the opponent goal (x > 0) sky-blue, ours yellow.
    const cv::Scalar goal = side > 0 ? cv::Scalar(235, 190, 80) : cv::Scalar(40, 220, 240);
    cv::rectangle(img, c.to_px({x, f.goal_width / 2}),
                  c.to_px({x + side * f.goal_depth, -f.goal_width / 2}), goal, -1);
    for (double y : {-f.goal_width / 2, f.goal_width / 2}) {
      cv::circle(img, c.to_px({x, y}), std::max(2, c.len(f.goal_post_radius)), white, -1,
                 cv::LINE_AA);
    }
  }
}

// libpng directly rather than OpenCV's imgcodecs: Debian's imgcodecs drags GDAL, GDCM
// and poppler into the process, some 30 MB of resident libraries in every robot.
Result<void> write_png(const std::string& path, const cv::Mat& bgr) {
  std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "wb"), &std::fclose);
  if (!file) return Error{path + ": cannot open for writing"};
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
  if (png == nullptr || info == nullptr) {
    png_destroy_write_struct(&png, &info);
    return Error{path + ": cannot start the PNG encoder"};
  }
  // libpng reports errors by longjmp; nothing with a destructor lives in this frame
  // between here and the end of the encoding.
  if (setjmp(png_jmpbuf(png))) {  // NOLINT(cert-err52-cpp)
    png_destroy_write_struct(&png, &info);
    return Error{path + ": PNG encoding failed"};
  }
  png_init_io(png, file.get());
  png_set_IHDR(png, info, static_cast<png_uint_32>(bgr.cols), static_cast<png_uint_32>(bgr.rows), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_bgr(png);
  png_write_info(png, info);
  for (int row = 0; row < bgr.rows; ++row) {
    png_write_row(png, const_cast<png_bytep>(bgr.ptr<png_byte>(row)));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fflush(file.get()) != 0) return Error{path + ": write failed"};
  return ok_result();
}

}  // namespace

Result<void> write_trajectory_png(const std::string& path, const PlotInput& input) {
  const auto& f = input.field;
  Canvas c{f.half_length() + f.carpet_border, f.half_width() + f.carpet_border, 0, 0};
  c.width = c.len(2 * c.half_x);
  const int legend_rows = static_cast<int>(std::min<std::size_t>(input.trials.size(), 12));
  c.height = kHeader + c.len(2 * c.half_y) + 10 + kFooterLine * (legend_rows + 1);
  cv::Mat img(c.height, c.width, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::rectangle(img, cv::Point(0, kHeader), cv::Point(c.width, kHeader + c.len(2 * c.half_y)),
                cv::Scalar(60, 150, 60), -1);
  draw_field(img, c, f);
  cv::putText(img, input.title, {10, 27}, cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 0, 0), 2,
              cv::LINE_AA);

  for (const auto& d : input.defenders) {
    cv::circle(img, c.to_px(d), c.len(input.body.radius), cv::Scalar(225, 225, 225), -1,
               cv::LINE_AA);
    cv::circle(img, c.to_px(d), c.len(input.body.radius), cv::Scalar(200, 90, 20), 3, cv::LINE_AA);
  }
  const auto a = input.attacker_start;
  cv::circle(img, c.to_px(a.position()), c.len(input.body.radius), cv::Scalar(150, 80, 230), 2,
             cv::LINE_AA);
  cv::arrowedLine(img, c.to_px(a.position()),
                  c.to_px(a.position() + 0.3 * sim::Vec2(std::cos(a.heading), std::sin(a.heading))),
                  cv::Scalar(150, 80, 230), 2, cv::LINE_AA);

  // The robot's paths first, thin and pale, so that the ball's stay on top: a trial that
  // never kicked still shows where the robot went.
  for (std::size_t t = 0; t < input.trials.size(); ++t) {
    const auto colour = kTrialColours[t % kTrialColours.size()];
    const cv::Scalar pale((colour[0] + 2 * 255) / 3, (colour[1] + 2 * 255) / 3,
                          (colour[2] + 2 * 255) / 3);
    for (const auto& seg : input.trials[t].segments) {
      if (seg.points.size() < 2 || seg.kind != sim::SegmentKind::kWalk) continue;
      std::vector<cv::Point> pixels;
      pixels.reserve(seg.points.size());
      for (const auto& p : seg.points) pixels.push_back(c.to_px(p));
      cv::polylines(img, pixels, false, pale, 1, cv::LINE_AA);
    }
  }
  for (std::size_t t = 0; t < input.trials.size(); ++t) {
    const auto colour = kTrialColours[t % kTrialColours.size()];
    for (const auto& seg : input.trials[t].segments) {
      if (seg.points.size() < 2 || seg.kind == sim::SegmentKind::kWalk) continue;
      std::vector<cv::Point> pixels;
      pixels.reserve(seg.points.size());
      for (const auto& p : seg.points) pixels.push_back(c.to_px(p));
      switch (seg.kind) {
        case sim::SegmentKind::kShot:
          cv::polylines(img, pixels, false, colour, 2, cv::LINE_AA);
          break;
        case sim::SegmentKind::kDribble:
          dashed_polyline(img, pixels, colour, 2);
          break;
        case sim::SegmentKind::kReplacement:
          cv::polylines(img, pixels, false, colour, 1, cv::LINE_AA);
          break;
        case sim::SegmentKind::kWalk:
          break;
      }
    }
  }
  cv::circle(img, c.to_px(input.ball_start), std::max(3, c.len(sim::kBallRadius * 2)),
             cv::Scalar(0, 140, 255), -1, cv::LINE_AA);

  int y = kHeader + c.len(2 * c.half_y) + kFooterLine;
  cv::putText(img, "dashed: dribble  solid: shot  thin: ball replaced  pale: robot's path", {10, y},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (int t = 0; t < legend_rows; ++t) {
    y += kFooterLine;
    const auto colour = kTrialColours[static_cast<std::size_t>(t) % kTrialColours.size()];
    cv::line(img, {10, y - 5}, {40, y - 5}, colour, 3);
    cv::putText(img, input.trials[static_cast<std::size_t>(t)].label, {48, y},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  return write_png(path, img);
}

}  // namespace cdemo::plot
