#include "cdemo/core/l1_scan.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace cdemo::core {
namespace {

std::vector<std::uint32_t> brute_force(const std::vector<std::vector<float>>& columns,
                                       const std::vector<float>& values, std::size_t rows,
                                       float bound) {
  std::vector<std::uint32_t> out;
  for (std::size_t r = 0; r < rows; ++r) {
    double sum = 0.0;
    for (std::size_t p = 0; p < values.size(); ++p) sum += std::fabs(values[p] - columns[p][r]);
    if (sum <= bound) out.push_back(static_cast<std::uint32_t>(r));
  }
  return out;
}

TEST(L1ScanTest, FindsExactlyTheRowsWithinTheBoundForEveryRowCountAndBound) {
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<float> distance(0.0F, 4.0F);
  for (const std::size_t rows : {0, 1, 7, 8, 9, 63, 64, 333}) {
    for (const std::size_t pairs : {1, 2, 3, 15, 30}) {
      std::vector<std::vector<float>> columns(pairs, std::vector<float>(rows));
      for (auto& column : columns) {
        for (auto& x : column) x = distance(rng);
      }
      // Some rows copy the query with small noise, so that hits exist at every bound.
      std::vector<float> values(pairs);
      for (auto& v : values) v = distance(rng);
      for (std::size_t r = 0; r < rows; r += 5) {
        for (std::size_t p = 0; p < pairs; ++p) {
          columns[p][r] = values[p] + 0.05F * static_cast<float>(r % 7);
        }
      }
      std::vector<const float*> pointers;
      for (const auto& column : columns) pointers.push_back(column.data());
      for (const float bound : {0.0F, 0.3F, 2.2F, 1e9F}) {
        std::vector<std::uint32_t> found;
        rows_within_l1(pointers.data(), values.data(), pairs, rows, bound, found);
        // Rows at exactly the bound may fall either way in float; none of ours do.
        EXPECT_EQ(found, brute_force(columns, values, rows, bound))
            << rows << " rows, " << pairs << " pairs, bound " << bound;
      }
    }
  }
}

TEST(L1ScanTest, AppendsWithoutClearing) {
  const std::vector<float> column{0.0F, 5.0F, 0.1F};
  const float* columns[] = {column.data()};
  const float values[] = {0.0F};
  std::vector<std::uint32_t> found{99};
  rows_within_l1(columns, values, 1, column.size(), 0.5F, found);
  EXPECT_EQ(found, (std::vector<std::uint32_t>{99, 0, 2}));
}

}  // namespace
}  // namespace cdemo::core
