// What a rogue (or buggy) robot would do to change stored corrections: a plain DDS
// program that writes one CorrectionSubmit with the op it is given (retract, revert,
// supersede)
// on the topic it is given, straight through the DDS API, not through StoreClient
// and its routing, and waits for the store's reply.
//   --topic submit   cdemo/correction_submit (a robot identity may publish it)
//   --topic teacher  cdemo/teacher_command (only teacher identities may)
// Prints one line and exits: 0 committed, 1 rejected (with the reason), 2 no reply
// within --timeout-ms, 3 the writer could not be created (permissions).
#include <cdemo/msg/cdemoPubSubTypes.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "cdemo/dds/identity.hpp"
#include "cdemo/dds/participant.hpp"
#include "cdemo/dds/topics.hpp"
#include "cdemo/util/cli_checks.hpp"

namespace {

struct Options {
  cdemo::dds::DdsOptions dds;
  std::string topic = "submit";
  std::string op = "retract";
  std::uint64_t target = 1;
  int timeout_ms = 5000;
};

cdemo::msg::CorrectionSubmit make_sample(const Options& o, std::uint32_t client_id,
                                         std::uint64_t incarnation) {
  cdemo::msg::CorrectionSubmit s;
  s.client_id(client_id);
  s.request_id(1);
  s.incarnation(incarnation);
  if (o.op == "retract") {
    s.op(cdemo::msg::OP_RETRACT);
    s.target_id(o.target);
  } else if (o.op == "supersede") {
    // What the issue-26 battery committed: a robot's supersede of a teacher's correction.
    s.op(cdemo::msg::OP_SUPERSEDE);
    s.target_id(o.target);
    s.choice().action(cdemo::msg::ACTION_DRIBBLE);
    s.choice().slot(7);
  } else {
    s.op(cdemo::msg::OP_REVERT);
    s.target_revision(o.target);
  }
  s.teacher_id("rogue");
  return s;
}

int run(const Options& o) {
  using Writer = cdemo::dds::Writer<cdemo::msg::CorrectionSubmitPubSubType>;
  using ReplyReader = cdemo::dds::Reader<cdemo::msg::CorrectionReplyPubSubType>;
  cdemo::dds::Participant participant(o.dds, "rogue_submitter");
  const auto client_id = cdemo::dds::random_client_id();
  const auto incarnation = cdemo::dds::random_incarnation();
  std::mutex mutex;
  std::condition_variable answered;
  std::optional<cdemo::msg::CorrectionReply> reply;
  ReplyReader replies(
      participant, cdemo::dds::kCorrectionReplyTopic, cdemo::dds::kCommandReaderProfile,
      [&](const cdemo::msg::CorrectionReply& r, const auto& /*info*/) {
        if (r.incarnation() != incarnation) return;
        std::lock_guard lock(mutex);
        reply = r;
        answered.notify_all();
      },
      {}, client_id);
  const char* topic =
      o.topic == "teacher" ? cdemo::dds::kTeacherCommandTopic : cdemo::dds::kCorrectionSubmitTopic;
  std::optional<Writer> writer;
  try {
    writer.emplace(participant, topic, cdemo::dds::kCommandWriterProfile);
  } catch (const std::runtime_error& e) {
    std::printf("no writer: %s\n", e.what());
    return 3;
  }
  const auto sample = make_sample(o, client_id, incarnation);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(o.timeout_ms);
  std::unique_lock lock(mutex);
  // Sent again every 200 ms until answered: the store may not have matched it yet.
  while (!reply && std::chrono::steady_clock::now() < deadline) {
    lock.unlock();
    if (writer->matched() > 0 && replies.matched() > 0 && !writer->write(sample)) {
      std::printf("write failed\n");
    }
    lock.lock();
    answered.wait_for(lock, std::chrono::milliseconds(200), [&] { return reply.has_value(); });
  }
  if (!reply) {
    std::printf("no reply on %s within %d ms (writer matched %d readers)\n", topic, o.timeout_ms,
                writer->matched());
    return 2;
  }
  const bool committed = reply->status() == cdemo::msg::REPLY_COMMITTED;
  const std::string reason = reply->reason().to_string();
  std::printf("%s %s on %s: %s at revision %llu%s%s\n", o.op.c_str(),
              std::to_string(o.target).c_str(), topic, committed ? "committed" : "rejected",
              static_cast<unsigned long long>(reply->revision()), reason.empty() ? "" : ": ",
              reason.c_str());
  return committed ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  using cdemo::util::in_range;
  CLI::App app{"rogue_submitter: one retract or revert, written with the plain DDS API"};
  Options o;
  app.add_option("--domain", o.dds.domain_id, "DDS domain")
      ->required()
      ->check(in_range(0, cdemo::util::kMaxDomainId));
  app.add_option("--security-dir", o.dds.security_dir, "DDS Security identity folder");
  app.add_option("--partition", o.dds.partition, "DDS partition");
  app.add_option("--topic", o.topic, "submit | teacher")
      ->capture_default_str()
      ->check(CLI::IsMember({"submit", "teacher"}));
  app.add_option("--op", o.op, "retract | revert | supersede")
      ->capture_default_str()
      ->check(CLI::IsMember({"retract", "revert", "supersede"}));
  app.add_option("--target", o.target, "correction id (retract) or revision (revert)")
      ->capture_default_str();
  app.add_option("--timeout-ms", o.timeout_ms, "wait this long for the reply")
      ->capture_default_str()
      ->check(in_range(1, 600000));
  CLI11_PARSE(app, argc, argv);
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::printf("error: %s\n", e.what());
    return 4;
  }
}
