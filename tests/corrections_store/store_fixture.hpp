#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "cdemo/core/free_space.hpp"
#include "cdemo/dds/participant.hpp"
#include "cdemo/store_client/store_client.hpp"
#include "support/test_support.hpp"

namespace cdemo::store_test {

using namespace std::chrono_literals;

inline std::string store_binary() { return test::binary("corrections_store/corrections_store"); }

inline dds::DdsOptions dds_options() {
  dds::DdsOptions o;
  o.domain_id = test::unique_domain_id();
  return o;
}

// A random valid state, different enough from the others that it conflicts with none.
inline core::ObservedState random_state(std::mt19937_64& rng, const core::DecisionConfig& config) {
  std::uniform_real_distribution<float> dist(0.0F, static_cast<float>(config.max_range_m));
  std::uniform_real_distribution<float> angle(-1.2F, 1.2F);
  auto s = core::make_open_state(config, angle(rng), 2.5F);
  for (auto& d : s.slot_dist) d = dist(rng);
  return s;
}

// The real store binary as a child process on this test's domain.
class StoreProcess {
 public:
  StoreProcess(const test::TempDir& dir, const std::string& db, const std::string& name,
               std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {
        "--db", db, "--domain", std::to_string(test::unique_domain_id()), "--log-level", "info"};
    args.insert(args.end(), extra.begin(), extra.end());
    process_ = std::make_unique<test::ChildProcess>(store_binary(), args, dir.file(name));
  }
  test::ChildProcess& process() { return *process_; }

 private:
  std::unique_ptr<test::ChildProcess> process_;
};

// Runs the store binary as a command (a subcommand) and waits for it.
struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline CommandResult run_store_command(const test::TempDir& dir, std::vector<std::string> args,
                                       const std::string& name) {
  args.push_back("--domain");
  args.push_back(std::to_string(test::unique_domain_id()));
  test::ChildProcess p(store_binary(), args, dir.file(name));
  CommandResult r;
  r.exit_code = p.wait(30s);
  r.out = p.stdout_text();
  r.err = p.stderr_text();
  return r;
}

}  // namespace cdemo::store_test
