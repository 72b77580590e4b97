// The store's admission control: per-writer rate, quota and round robin.
#include "cdemo/store_service/admission.hpp"

#include <gtest/gtest.h>

namespace cdemo::store_service {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

WriterId writer(std::uint8_t n) {
  WriterId id{};
  id[0] = n;
  return id;
}

AdmissionOptions small() {
  AdmissionOptions o;
  o.submissions_per_s = 10;
  o.submission_burst = 10;
  o.catch_ups_per_s = 1;
  o.catch_up_burst = 1;
  o.queued_per_writer = 5;
  o.queued_total = 8;
  o.max_writers = 3;
  o.refusal_replies_per_s = 2;
  return o;
}

TEST(Admission, AFloodingWriterDelaysAnotherByOneItemPerRound) {
  FairQueue<int> queue(small());
  const auto now = Clock::now();
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(queue.push(writer(1), RequestKind::kSubmission, 100 + i, now).admission,
              Admission::kQueued);
  }
  EXPECT_EQ(queue.push(writer(2), RequestKind::kSubmission, 200, now).admission,
            Admission::kQueued);
  const auto batch = queue.pop_batch(3);
  ASSERT_EQ(batch.size(), 3U);
  EXPECT_EQ(batch[0], 100);
  EXPECT_EQ(batch[1], 200);  // the second writer's only item comes second, not sixth
  EXPECT_EQ(batch[2], 101);
  EXPECT_EQ(queue.size(), 3U);
}

TEST(Admission, AWriterOverItsQuotaOrRateIsRefusedAndAnsweredAtABoundedRate) {
  FairQueue<int> queue(small());
  auto now = Clock::now();
  for (int i = 0; i < 5; ++i) (void)queue.push(writer(1), RequestKind::kSubmission, i, now);
  auto verdict = queue.push(writer(1), RequestKind::kSubmission, 5, now);
  EXPECT_EQ(verdict.admission, Admission::kOverWriterQuota);
  EXPECT_TRUE(verdict.answer);
  (void)queue.pop_batch(100);
  // 6 of its 10 tokens are gone; 4 more, then the rate refuses.
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(queue.push(writer(1), RequestKind::kSubmission, i, now).admission,
              Admission::kQueued);
  }
  verdict = queue.push(writer(1), RequestKind::kSubmission, 0, now);
  EXPECT_EQ(verdict.admission, Admission::kOverRate);
  EXPECT_TRUE(verdict.answer);  // the second refusal answered
  verdict = queue.push(writer(1), RequestKind::kSubmission, 0, now);
  EXPECT_EQ(verdict.admission, Admission::kOverRate);
  EXPECT_FALSE(verdict.answer);  // the third is not: 2 refusal replies a second
  // Another writer is untouched by the first one's limits.
  EXPECT_EQ(queue.push(writer(2), RequestKind::kSubmission, 0, now).admission, Admission::kQueued);
  // A second later the first may go on.
  now += 1s;
  EXPECT_EQ(queue.push(writer(1), RequestKind::kSubmission, 0, now).admission, Admission::kQueued);
}

TEST(Admission, CatchUpsHaveTheirOwnSlowerRate) {
  FairQueue<int> queue(small());
  const auto now = Clock::now();
  EXPECT_EQ(queue.push(writer(1), RequestKind::kCatchUp, 0, now).admission, Admission::kQueued);
  EXPECT_EQ(queue.push(writer(1), RequestKind::kCatchUp, 0, now).admission, Admission::kOverRate);
  EXPECT_EQ(queue.push(writer(1), RequestKind::kSubmission, 0, now).admission, Admission::kQueued);
}

TEST(Admission, TheTotalQueueAndTheNumberOfWritersAreBounded) {
  FairQueue<int> queue(small());
  auto now = Clock::now();
  for (int i = 0; i < 5; ++i) (void)queue.push(writer(1), RequestKind::kSubmission, i, now);
  for (int i = 0; i < 3; ++i) (void)queue.push(writer(2), RequestKind::kSubmission, i, now);
  EXPECT_EQ(queue.size(), 8U);
  EXPECT_EQ(queue.push(writer(3), RequestKind::kSubmission, 0, now).admission,
            Admission::kQueueFull);
  (void)queue.pop_batch(100);
  // writers 1, 2, 3 are tracked; a fourth is refused while they are not idle...
  EXPECT_EQ(queue.push(writer(4), RequestKind::kSubmission, 0, now).admission,
            Admission::kTooManyWriters);
  // ...and admitted once their buckets have refilled and they can be forgotten.
  now += 2s;
  EXPECT_EQ(queue.push(writer(4), RequestKind::kSubmission, 0, now).admission, Admission::kQueued);
  EXPECT_LE(queue.writers(), 3U);
}

TEST(Admission, OptionsAreCheckedAtConstruction) {
  auto o = small();
  o.submissions_per_s = 0;
  EXPECT_THROW(FairQueue<int>{o}, std::invalid_argument);
  o = small();
  o.queued_total = 0;
  EXPECT_THROW(FairQueue<int>{o}, std::invalid_argument);
}

}  // namespace
}  // namespace cdemo::store_service
