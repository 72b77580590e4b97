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

// The same index from the pixel's bytes loaded as one little-endian word (b in the low
// byte, then g, r, and one byte past the pixel that is ignored): one load per pixel
// instead of three.
[[nodiscard]] inline int colour_table_index_packed(std::uint32_t bgrx) {
  return static_cast<int>(((bgrx << 7) & 0x7C00U) | ((bgrx >> 6) & 0x3E0U) |
                          ((bgrx >> 19) & 0x1FU));
}

}  // namespace cdemo::vision
