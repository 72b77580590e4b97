#include "cdemo/core/l1_scan.hpp"

#include <cmath>
#include <cstring>

namespace cdemo::core {
namespace {

// GCC/Clang vector extensions: 8 floats, AVX2 in the avx2 clone, SSE pairs otherwise.
using Floats8 = float __attribute__((vector_size(32)));
using Ints8 = std::int32_t __attribute__((vector_size(32)));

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
    !defined(__SANITIZE_ADDRESS__)
__attribute__((target_clones("avx2", "default")))
#endif
void rows_within_l1(const float* const* columns, const float* values, std::size_t pairs,
                    std::size_t rows, float bound, std::vector<std::uint32_t>& out) {
  const Ints8 abs_mask = {0x7fffffff, 0x7fffffff, 0x7fffffff, 0x7fffffff,
                          0x7fffffff, 0x7fffffff, 0x7fffffff, 0x7fffffff};
  std::size_t r = 0;
  for (; r + 8 <= rows; r += 8) {
    Floats8 acc = {0, 0, 0, 0, 0, 0, 0, 0};
    bool distant = false;
    for (std::size_t p = 0; p < pairs; ++p) {
      Floats8 x;
      std::memcpy(&x, columns[p] + r, sizeof x);
      const Floats8 d = values[p] - x;
      Ints8 bits;
      std::memcpy(&bits, &d, sizeof bits);
      bits &= abs_mask;
      Floats8 magnitude;
      std::memcpy(&magnitude, &bits, sizeof magnitude);
      acc += magnitude;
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
