#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cdemo::core {

// Appends to `out` every row r in [0, rows) with
//   sum_p |values[p] - columns[p][r]| <= bound,
// in ascending order. The columns are stored column by column (columns[p] has
// `rows` floats). Eight rows at a time, and a block of eight stops summing as soon
// as all of its partial sums are above the bound, so a scan over mostly distant
// rows reads only the first few columns.
void rows_within_l1(const float* const* columns, const float* values, std::size_t pairs,
                    std::size_t rows, float bound, std::vector<std::uint32_t>& out);

}  // namespace cdemo::core
