// The etcd engine reads its log in windows of 1000 revisions, each a range bounded to
// its window (etcd 3.4 visits every key of a range's span whatever its limit, so an
// open-ended span paged through cost the square of the log: a gateway's opening on
// 1,000,000 corrections took 6 minutes). A log of several windows must be read whole,
// at the opening and when a reader follows a writer. Seen failing with every second
// window skipped (first = last + 1001): the reopened store stopped with an error.
#include <gtest/gtest.h>

#include <random>

#include "cdemo/store/etcd_store.hpp"
#include "etcd_fixture.hpp"
#include "store_fixture.hpp"

namespace cdemo::store {
namespace {

using store_test::random_state;

class EtcdLogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (auto why = etcd_test::etcd_unavailable()) GTEST_SKIP() << *why;
    cluster_ = std::make_unique<etcd_test::EtcdCluster>(dir_, etcd_test::EtcdCluster::Options{1});
    ASSERT_TRUE(cluster_->wait_ready()) << "etcd did not become ready";
  }
  std::unique_ptr<EtcdStore> open_store() {
    EtcdStoreOptions o;
    o.client.endpoints = cluster_->endpoints();
    o.prefix = "/team/";
    auto opened = EtcdStore::open(o);
    EXPECT_TRUE(opened.ok()) << (opened.ok() ? "" : opened.error().message);
    return opened.ok() ? std::move(opened).value() : nullptr;
  }
  ChangeRequest request(std::uint64_t id, ChangeOp op) {
    ChangeRequest r;
    r.client_id = 1;
    r.incarnation = 5;
    r.request_id = id;
    r.op = op;
    r.point = core::DecisionPoint::kAction;
    r.state = random_state(rng_, config_);
    r.choice = core::Choice{core::Action::kShoot, -1};
    r.author_robot = 2;
    r.teacher = "t";
    return r;
  }

  test::TempDir dir_;
  core::DecisionConfig config_;
  std::mt19937_64 rng_{8};
  std::unique_ptr<etcd_test::EtcdCluster> cluster_;
};

TEST_F(EtcdLogTest, ALogOfSeveralWindowsIsReadWholeAtTheOpeningAndWhenFollowing) {
  constexpr std::uint64_t kAdds = 2345;  // windows 1-1000, 1001-2000, 2001-2346
  auto writer = open_store();
  auto follower = open_store();
  ASSERT_TRUE(writer && follower);
  for (std::uint64_t next = 1; next <= kAdds;) {
    std::vector<ChangeRequest> batch;
    for (; batch.size() < 200 && next <= kAdds; ++next)
      batch.push_back(request(next, ChangeOp::kAdd));
    for (const auto& o : writer->commit(batch))
      ASSERT_EQ(o.status, ChangeOutcome::Status::kCommitted) << o.reason;
  }
  auto retract = request(kAdds + 1, ChangeOp::kRetract);
  retract.target_id = 1000;
  ASSERT_EQ(writer->commit({retract})[0].status, ChangeOutcome::Status::kCommitted);
  auto reopened = open_store();
  ASSERT_TRUE(reopened);
  auto moved = follower->refresh();
  ASSERT_TRUE(moved.ok()) << moved.error().message;
  for (const auto* s : {reopened.get(), follower.get()}) {
    EXPECT_EQ(s->revision(), kAdds + 1);
    EXPECT_EQ(s->live_count(), kAdds - 1);
    const auto all = s->newest_after(0);
    ASSERT_EQ(all.size(), kAdds);
    // In revision order: ids 1..2345 but 1000, then 1000 retracted at the last one.
    for (std::uint64_t i = 0; i + 1 < kAdds; ++i)
      EXPECT_EQ(all[i].id, i + 1 < 1000 ? i + 1 : i + 2) << "at " << i;
    EXPECT_EQ(all.back().id, 1000U);
    EXPECT_FALSE(all.back().live);
    const auto tail = s->newest_after(2000);
    EXPECT_EQ(tail.size(), kAdds - 2000 + 1);  // ids 2001..2345 and the retracted 1000
    auto history = s->history(1000);
    ASSERT_TRUE(history.ok()) << history.error().message;
    EXPECT_EQ(history.value().size(), 2U);
  }
  EXPECT_EQ(reopened->check(), std::vector<std::string>{});
}

}  // namespace
}  // namespace cdemo::store
