#pragma once

#include <cstdint>

namespace cdemo::vision {

// An 8-bit colour in OpenCV's channel order.
struct Bgr {
  std::uint8_t b = 0;
  std::uint8_t g = 0;
  std::uint8_t r = 0;
};

// Index into a 32 K-entry colour table: 5 bits per channel, blue highest. The detectors
// classify pixels through such tables, so a class costs one load per pixel.
[[nodiscard]] inline int colour_table_index(std::uint8_t b, std::uint8_t g, std::uint8_t r) {
  return ((b >> 3) << 10) | ((g >> 3) << 5) | (r >> 3);
}

}  // namespace cdemo::vision
