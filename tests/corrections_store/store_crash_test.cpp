// Kill -9 the store during a burst from several client processes, restart it, and
// check the history: every acknowledged submission is there with its revision, none
// twice, revisions contiguous, and the retrying clients end with one copy of each.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "cdemo/store/store.hpp"
#include "store_fixture.hpp"

namespace cdemo::store_test {
namespace {

struct Ack {
  std::uint64_t revision = 0;
  std::uint64_t correction_id = 0;
};

std::map<int, Ack> read_acks(const std::string& path) {
  std::map<int, Ack> acks;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    int request = 0;
    Ack ack;
    std::string status;
    if (fields >> request >> ack.revision >> ack.correction_id >> status) acks[request] = ack;
  }
  return acks;
}

TEST(StoreCrashTest, AcknowledgedSubmissionsSurviveKillNineAndRetriesAreStoredOnce) {
  test::TempDir dir;
  const std::string db = dir.file("crash.db");
  constexpr int kClients = 3;
  constexpr int kPerClient = 400;
  auto store = std::make_unique<StoreProcess>(dir, db, "store1");
  std::vector<std::unique_ptr<test::ChildProcess>> clients;
  for (int c = 1; c <= kClients; ++c) {
    clients.push_back(std::make_unique<test::ChildProcess>(
        test::binary("tests/corrections_store/store_test_client"),
        std::vector<std::string>{
            "--domain", std::to_string(test::unique_domain_id()), "--client-id", std::to_string(c),
            "--count", std::to_string(kPerClient), "--out", dir.file("acks" + std::to_string(c))},
        dir.file("client" + std::to_string(c))));
  }
  auto acked = [&] {
    std::size_t n = 0;
    for (int c = 1; c <= kClients; ++c) n += read_acks(dir.file("acks" + std::to_string(c))).size();
    return n;
  };
  // Mid-burst: some, not all, acknowledged.
  ASSERT_TRUE(test::wait_until([&] { return acked() >= 200; }, 60s))
      << store->process().stderr_text() << clients[0]->stderr_text();
  ASSERT_EQ(store->process().stop(SIGKILL, 5s), 128 + SIGKILL);
  std::map<int, std::map<int, Ack>> before;
  for (int c = 1; c <= kClients; ++c) before[c] = read_acks(dir.file("acks" + std::to_string(c)));
  std::size_t acked_before = 0;
  for (const auto& [c, acks] : before) acked_before += acks.size();
  EXPECT_LT(acked_before, static_cast<std::size_t>(kClients * kPerClient))
      << "the kill came too late to test anything";
  store = std::make_unique<StoreProcess>(dir, db, "store2");
  for (auto& client : clients) {
    EXPECT_EQ(client->wait(90s), 0) << client->stderr_text();
  }
  EXPECT_EQ(store->process().stop(SIGTERM, 5s), 0) << store->process().stderr_text();

  store::StoreOptions options;
  options.db_path = db;
  auto opened = store::CorrectionStore::open(options);
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  auto& s = *opened.value();
  EXPECT_TRUE(s.check().empty());  // includes contiguous revisions and versions
  EXPECT_EQ(s.revision(), static_cast<std::uint64_t>(kClients * kPerClient));
  const auto live = s.live_at().value();
  ASSERT_EQ(live.size(), static_cast<std::size_t>(kClients * kPerClient));
  std::map<std::string, const core::Correction*> by_tag;
  for (const auto& c : live) {
    EXPECT_TRUE(by_tag.emplace(c.teacher, &c).second) << c.teacher << " stored twice";
  }
  for (int c = 1; c <= kClients; ++c) {
    // Acknowledged before the crash: there, under the same revision.
    for (const auto& [request, ack] : before[c]) {
      const auto tag = "c" + std::to_string(c) + "-" + std::to_string(request);
      ASSERT_EQ(by_tag.count(tag), 1U) << tag << " was acknowledged and is lost";
      EXPECT_EQ(by_tag.at(tag)->revision, ack.revision) << tag;
      EXPECT_EQ(by_tag.at(tag)->id, ack.correction_id) << tag;
    }
    const auto all = read_acks(dir.file("acks" + std::to_string(c)));
    EXPECT_EQ(all.size(), static_cast<std::size_t>(kPerClient));
    for (const auto& [request, ack] : all) {
      const auto tag = "c" + std::to_string(c) + "-" + std::to_string(request);
      ASSERT_EQ(by_tag.count(tag), 1U) << tag;
      EXPECT_EQ(by_tag.at(tag)->revision, ack.revision) << tag;
    }
  }
}

}  // namespace
}  // namespace cdemo::store_test
