// Result: an error asked of a success is a logic error, not undefined behaviour
// (issue 26: Result<void>::error() dereferenced an empty optional).
#include "cdemo/core/result.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <variant>

namespace cdemo {
namespace {

TEST(ResultTest, ErrorOfASuccessThrows) {
  const Result<void> fine = ok_result();
  EXPECT_THROW((void)fine.error(), std::logic_error);
  const Result<int> value(3);
  EXPECT_THROW((void)value.error(), std::bad_variant_access);
  const Result<void> failed = Error{"why"};
  EXPECT_EQ(failed.error().message, "why");
}

}  // namespace
}  // namespace cdemo
