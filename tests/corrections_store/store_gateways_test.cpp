// Two corrections_store gateways (--backend etcd) serving one DDS domain in front of
// one etcd cluster; one is SIGKILLed mid-burst and the submitters carry on through
// the other, without a restart. Seen failing with the head compare removed (the two
// gateways overwrote each other: 450 acknowledged in 448 revisions).
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "cdemo/store/etcd_store.hpp"
#include "etcd_fixture.hpp"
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

class GatewaysTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (auto why = etcd_test::etcd_unavailable()) GTEST_SKIP() << *why;
    cluster_ = std::make_unique<etcd_test::EtcdCluster>(dir_, etcd_test::EtcdCluster::Options{3});
    ASSERT_TRUE(cluster_->wait_ready());
  }
  std::unique_ptr<StoreProcess> gateway(const std::string& name) {
    return std::make_unique<StoreProcess>(
        dir_, dir_.file(name + ".db"), name,
        std::vector<std::string>{"--backend", "etcd", "--etcd-endpoints",
                                 cluster_->endpoints_text(), "--etcd-prefix", "/team/",
                                 "--etcd-timeout-ms", "2000"});
  }

  test::TempDir dir_;
  std::unique_ptr<etcd_test::EtcdCluster> cluster_;
};

TEST_F(GatewaysTest, SubmittersCarryOnThroughTheOtherGatewayWhenOneIsKilled) {
  constexpr int kClients = 3;
  constexpr int kPerClient = 150;
  auto a = gateway("gateway-a");
  auto b = gateway("gateway-b");
  std::vector<std::unique_ptr<test::ChildProcess>> clients;
  for (int c = 1; c <= kClients; ++c) {
    clients.push_back(std::make_unique<test::ChildProcess>(
        test::binary("tests/corrections_store/store_test_client"),
        std::vector<std::string>{
            "--domain", std::to_string(test::unique_domain_id()), "--client-id", std::to_string(c),
            "--count", std::to_string(kPerClient), "--out", dir_.file("acks" + std::to_string(c))},
        dir_.file("client" + std::to_string(c))));
  }
  auto acked = [&] {
    std::size_t n = 0;
    for (int c = 1; c <= kClients; ++c)
      n += read_acks(dir_.file("acks" + std::to_string(c))).size();
    return n;
  };
  ASSERT_TRUE(test::wait_until([&] { return acked() >= 100; }, 60s))
      << a->process().stderr_text() << clients[0]->stderr_text();
  ASSERT_EQ(a->process().stop(SIGKILL, 5s), 128 + SIGKILL);
  const auto killed_at = std::chrono::steady_clock::now();
  const auto acked_before = acked();
  EXPECT_LT(acked_before, static_cast<std::size_t>(kClients * kPerClient))
      << "the kill came too late to test anything";
  ASSERT_TRUE(test::wait_until([&] { return acked() > acked_before + 10; }, 30s))
      << b->process().stderr_text();
  const auto carried_on_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                                 std::chrono::steady_clock::now() - killed_at)
                                 .count();
  for (auto& client : clients) EXPECT_EQ(client->wait(120s), 0) << client->stderr_text();
  // The store's status names the engine, its endpoints, the quorum and the gateway that
  // serves now (seen failing with the StoreStatus fields not filled in: no such line).
  const auto status = run_store_command(dir_, {"status", "--timeout", "5"}, "status");
  EXPECT_NE(status.out.find("served by gateway "), std::string::npos) << status.out;
  EXPECT_NE(status.out.find("/" + std::to_string(b->process().pid()) + ": engine etcd at " +
                            cluster_->endpoints_text() +
                            " prefix /team/, its etcd quorum "
                            "answering"),
            std::string::npos)
      << status.out;
  EXPECT_EQ(b->process().stop(SIGTERM, 10s), 0) << b->process().stderr_text();
  std::cout << "gateway killed after " << acked_before << " acknowledgements; the next 10 came "
            << carried_on_ms << " ms later through the other\n";

  store::EtcdStoreOptions options;
  options.client.endpoints = cluster_->endpoints();
  options.prefix = "/team/";
  options.read_only = true;
  auto opened = store::EtcdStore::open(options);
  ASSERT_TRUE(opened.ok()) << opened.error().message;
  auto& s = *opened.value();
  EXPECT_EQ(s.check(), std::vector<std::string>{});
  EXPECT_EQ(s.revision(), static_cast<std::uint64_t>(kClients * kPerClient));
  const auto live = s.live_at().value();
  ASSERT_EQ(live.size(), static_cast<std::size_t>(kClients * kPerClient));
  std::map<std::string, const core::Correction*> by_tag;
  for (const auto& c : live) {
    EXPECT_TRUE(by_tag.emplace(c.teacher, &c).second) << c.teacher << " stored twice";
  }
  for (int c = 1; c <= kClients; ++c) {
    const auto all = read_acks(dir_.file("acks" + std::to_string(c)));
    EXPECT_EQ(all.size(), static_cast<std::size_t>(kPerClient));
    for (const auto& [request, ack] : all) {
      const auto tag = "c" + std::to_string(c) + "-" + std::to_string(request);
      ASSERT_EQ(by_tag.count(tag), 1U) << tag << " was acknowledged and is lost";
      EXPECT_EQ(by_tag.at(tag)->revision, ack.revision) << tag;
      EXPECT_EQ(by_tag.at(tag)->id, ack.correction_id) << tag;
    }
  }
}

}  // namespace
}  // namespace cdemo::store_test
