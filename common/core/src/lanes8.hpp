#pragma once

#include <cstdint>
#include <cstring>

// Eight floats at a time for the scan kernels (GCC/Clang vector extensions): AVX2 in
// their avx2 clones, pairs of SSE registers in the baseline ones. Private to cdemo_core.
namespace cdemo::core::lanes8 {

using Floats8 = float __attribute__((vector_size(32)));
using Ints8 = std::int32_t __attribute__((vector_size(32)));

// acc += |value - column[0..8)|, by clearing the sign bit. Always inlined, so that it
// is compiled for the clone that calls it (and by reference: a 32-byte vector by
// value would change the ABI between clones).
[[gnu::always_inline]] inline void add_abs_diff(Floats8& acc, float value, const float* column) {
  const Ints8 abs_mask = {0x7fffffff, 0x7fffffff, 0x7fffffff, 0x7fffffff,
                          0x7fffffff, 0x7fffffff, 0x7fffffff, 0x7fffffff};
  Floats8 x;
  std::memcpy(&x, column, sizeof x);
  const Floats8 d = value - x;
  Ints8 bits;
  std::memcpy(&bits, &d, sizeof bits);
  bits &= abs_mask;
  Floats8 magnitude;
  std::memcpy(&magnitude, &bits, sizeof magnitude);
  acc += magnitude;
}

}  // namespace cdemo::core::lanes8
