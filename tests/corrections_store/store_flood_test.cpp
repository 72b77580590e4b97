// A flooding peer must not stop the store from serving a well-behaved client, and
// must not keep the store from stopping (issue 13). The flooders are real processes
// on this test's domain: one writes 150,000 submissions at 25,000/s (five times the
// store's admission rate for one writer), each from a new client id, the other as
// many new keys of a keyed variant of the type.
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <thread>

#include "store_fixture.hpp"

namespace cdemo::store_test {
namespace {

using Clock = std::chrono::steady_clock;

// The CLI's default --timeout-ms: what a teacher at a terminal waits for an answer.
// The bounds are properties of the release build. Under ThreadSanitizer every
// process here runs 5-15 times slower on the same 2 cores, so the bounds scale; the
// release ctest checks the real ones.
#if defined(__SANITIZE_THREAD__)
constexpr int kSlowdown = 4;
#else
constexpr int kSlowdown = 1;
#endif
constexpr auto kDeadline = 5s * kSlowdown;

std::string flooder_binary() { return test::binary("tests/corrections_store/store_flooder"); }

// The store's warnings and errors, for a failure message.
std::string warnings(const std::string& log) {
  std::string out;
  std::size_t begin = 0;
  while (begin < log.size()) {
    const auto end = std::min(log.find('\n', begin), log.size());
    const auto line = log.substr(begin, end - begin);
    if (line.find("warn") != std::string::npos || line.find("error") != std::string::npos) {
      out += line + "\n";
    }
    begin = end + 1;
  }
  return out.size() > 4000 ? out.substr(out.size() - 4000) : out;
}

struct Latencies {
  std::vector<double> ms;
  int failed = 0;
  std::string first_failure;
  [[nodiscard]] double max() const {
    return ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end());
  }
};

void submit_one(store_client::StoreClient& client, std::mt19937_64& rng,
                const core::DecisionConfig& config, Latencies& out) {
  const auto start = Clock::now();
  const auto outcome = client.add(core::DecisionPoint::kAction, random_state(rng, config),
                                  core::Choice{core::Action::kShoot, -1}, 3, "teacher", kDeadline);
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  if (outcome.accepted()) {
    out.ms.push_back(ms);
  } else if (out.failed++ == 0) {
    out.first_failure = outcome.reason;
  }
}

TEST(StoreFlood, AWellBehavedClientIsServedThroughAFloodAndTheStoreStopsOnSigterm) {
  test::TempDir dir;
  // After a flood the store's DDS teardown sometimes takes more than 5 s (seen in 3 of
  // about 8 full runs: "shutdown still leaving DDS after 5000 ms"; the cause is inside
  // Fast DDS's participant deletion and is not found yet). The stop deadline is what
  // keeps SIGTERM bounded then, with nothing lost: every acknowledged change is already
  // committed. So this store's deadline is inside the bound checked below.
  StoreProcess store(dir, dir.file("corrections.db"), "store", {"--stop-timeout-ms", "1500"});
  dds::Participant participant(dds_options(), "store_flood_test");
  core::DecisionConfig config;
  store_client::StoreClient client(participant, 11, config);
  ASSERT_TRUE(client.wait_for_store(10s)) << store.process().stderr_text();

  const auto domain = std::to_string(test::unique_domain_id());
  test::ChildProcess keyless(flooder_binary(),
                             {"--domain", domain, "--count", "150000", "--rate", "25000"},
                             dir.file("flood_keyless"));
  test::ChildProcess keyed(flooder_binary(),
                           {"--domain", domain, "--count", "150000", "--keyed", "--rate", "25000"},
                           dir.file("flood_keyed"));
  std::mt19937_64 rng(3);
  Latencies during;
  const auto give_up = Clock::now() + 150s;  // bounded even if a flooder hangs
  while ((keyless.running() || keyed.running()) && Clock::now() < give_up) {
    submit_one(client, rng, config, during);
  }
  ASSERT_EQ(keyless.wait(10s), 0) << keyless.stderr_text();
  ASSERT_EQ(keyed.wait(10s), 0) << keyed.stderr_text();
  EXPECT_NE(keyless.stdout_text().find("matched 1"), std::string::npos) << keyless.stdout_text();
  // The keyed variant does not even match the keyless reader.
  EXPECT_NE(keyed.stdout_text().find("matched 0"), std::string::npos) << keyed.stdout_text();

  Latencies after;
  for (int i = 0; i < 10; ++i) submit_one(client, rng, config, after);

  EXPECT_GE(during.ms.size(), 5U) << "too few submissions during the flood";
  EXPECT_EQ(during.failed, 0) << during.first_failure << "\n"
                              << warnings(store.process().stderr_text());
  EXPECT_LT(during.max(), 5000.0 * kSlowdown);
  EXPECT_EQ(after.failed, 0) << after.first_failure;
  EXPECT_EQ(after.ms.size(), 10U);
  std::printf("during the flood: %zu served, max %.0f ms; after: max %.0f ms\n", during.ms.size(),
              during.max(), after.max());

  const auto stop_start = Clock::now();
  const int code = store.process().stop(SIGTERM, 10s);
  const double stop_s = std::chrono::duration<double>(Clock::now() - stop_start).count();
  EXPECT_NE(code, -1) << "the store ignored SIGTERM";
  EXPECT_LT(stop_s, 2.0 * kSlowdown) << store.process().stderr_text();
  EXPECT_NE(store.process().stderr_text().find("refused"), std::string::npos)
      << "the flood never reached the rate limit";
}

}  // namespace
}  // namespace cdemo::store_test
