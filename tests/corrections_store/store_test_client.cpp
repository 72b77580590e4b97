// A submitter process for the crash test: adds --count corrections with request ids
// 1..count, retrying each until the store answers, and logs every acknowledgement
// ("request revision correction_id status") to --out as soon as it arrives.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <random>

#include "cdemo/core/free_space.hpp"
#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/participant.hpp"
#include "cdemo/store_client/store_client.hpp"
#include "cdemo/util/cli_checks.hpp"

int main(int argc, char** argv) {
  using cdemo::util::in_range;
  using cdemo::util::kMaxDomainId;
  CLI::App app{"store_test_client: submits a burst of corrections (crash test)"};
  int domain = 0;
  std::uint32_t client_id = 1;
  int count = 100;
  std::string out_path;
  int timeout_ms = 30000;
  app.add_option("--domain", domain, "DDS domain")->required()->check(in_range(0, kMaxDomainId));
  app.add_option("--client-id", client_id, "client id")
      ->required()
      ->check(in_range<std::uint32_t>(1, UINT32_MAX));
  app.add_option("--count", count, "corrections to add")
      ->capture_default_str()
      ->check(in_range(0, 100000000));
  app.add_option("--out", out_path, "acknowledgement log")->required();
  app.add_option("--timeout-ms", timeout_ms, "give up on one submission after this")
      ->capture_default_str()
      ->check(in_range(1, 3600000));
  CLI11_PARSE(app, argc, argv);

  cdemo::dds::DdsOptions options;
  options.domain_id = domain;
  cdemo::dds::Participant participant(options, "store_test_client");
  cdemo::core::DecisionConfig config;
  cdemo::store_client::ClientOptions client_options;
  client_options.first_request_id = 1;
  client_options.max_retry_interval = std::chrono::milliseconds(200);
  cdemo::store_client::StoreClient client(participant, client_id, config, client_options);
  std::FILE* out = std::fopen(out_path.c_str(), "w");
  if (out == nullptr) return 1;
  std::mt19937_64 rng(client_id);
  std::uniform_real_distribution<float> dist(0.0F, 4.0F);
  for (int i = 1; i <= count; ++i) {
    auto state = cdemo::core::make_open_state(config, 0.1F, 2.0F);
    for (auto& d : state.slot_dist) d = dist(rng);
    cdemo::msg::CorrectionSubmit s;
    s.request_id(static_cast<std::uint64_t>(i));
    s.op(cdemo::msg::OP_ADD);
    s.point(cdemo::msg::DECISION_ACTION);
    s.state(cdemo::dds::to_msg(state));
    s.choice(cdemo::dds::to_msg(cdemo::core::Choice{cdemo::core::Action::kDribble, -1}));
    s.author_robot(client_id);
    s.teacher_id("c" + std::to_string(client_id) + "-" + std::to_string(i));
    const auto outcome = client.submit(s, std::chrono::milliseconds(timeout_ms));
    if (!outcome.accepted()) {
      std::fprintf(stderr, "request %d: %s %s\n", i,
                   std::string(cdemo::store_client::to_string(outcome.status)).c_str(),
                   outcome.reason.c_str());
      return 1;
    }
    std::fprintf(out, "%d %llu %llu %s\n", i, static_cast<unsigned long long>(outcome.revision),
                 static_cast<unsigned long long>(outcome.correction_id),
                 std::string(cdemo::store_client::to_string(outcome.status)).c_str());
    std::fflush(out);
  }
  std::fclose(out);
  return 0;
}
