#include "cdemo/core/l1_scan.hpp"

#include <cmath>
#include <cstring>

#include "lanes8.hpp"

namespace cdemo::core {
namespace {

using lanes8::Floats8;
using lanes8::Ints8;

// How many columns are summed between two checks of the early exit.
constexpr std::size_t kPairsPerCheck = 3;

bool all_above(const Floats8& acc, float bound) {
  const Ints8 above = acc > bound;  // each lane all ones or all zeros
  std::uint64_t words[4];
  std::memcpy(words, &above, sizeof words);
  return (words[0] & words[1] & words[2] & words[3]) == ~std::uint64_t{0};
}

}  // namespace

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
__attribute__((target_clones("avx2", "default")))
#endif
void rows_within_l1(const float* const* columns, const float* values, std::size_t pairs,
                    std::size_t rows, float bound, std::vector<std::uint32_t>& out) {
  std::size_t r = 0;
  for (; r + 8 <= rows; r += 8) {
    Floats8 acc = {0, 0, 0, 0, 0, 0, 0, 0};
    bool distant = false;
    for (std::size_t p = 0; p < pairs; ++p) {
      lanes8::add_abs_diff(acc, values[p], columns[p] + r);
      // Partial sums only grow: once every lane is above, none can come back.
      if ((p + 1) % kPairsPerCheck == 0 && all_above(acc, bound)) {
        distant = true;
        break;
      }
    }
    if (distant) continue;
    for (int lane = 0; lane < 8; ++lane) {
      if (acc[lane] <= bound)
        out.push_back(static_cast<std::uint32_t>(r) + static_cast<std::uint32_t>(lane));
    }
  }
  for (; r < rows; ++r) {
    float acc = 0.0F;
    for (std::size_t p = 0; p < pairs && acc <= bound; ++p)
      acc += std::fabs(values[p] - columns[p][r]);
    if (acc <= bound) out.push_back(static_cast<std::uint32_t>(r));
  }
}

}  // namespace cdemo::core
