// corrections_store: the team's correction database, served over DDS, plus the
// subcommands people use on it (docs/store.md).
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include "backend.hpp"
#include "cdemo/dds/cli_options.hpp"
#include "cdemo/dds/convert.hpp"
#include "cdemo/dds/identity.hpp"
#include "cdemo/dds/participant.hpp"
#include "cdemo/formats/config_files.hpp"
#include "cdemo/formats/json_formats.hpp"
#include "cdemo/store/store.hpp"
#include "cdemo/store_client/store_client.hpp"
#include "cdemo/store_service/service.hpp"
#include "cdemo/util/cli_checks.hpp"
#include "cdemo/util/exit_deadline.hpp"
#include "cdemo/util/logging.hpp"
#include "cdemo/util/output_file.hpp"
#include "cdemo/util/progress.hpp"
#include "cdemo/util/signals.hpp"
#include "status.hpp"

namespace {

using cdemo::Error;
using cdemo::Result;
namespace core = cdemo::core;
namespace store = cdemo::store;
namespace formats = cdemo::formats;

struct Options {
  std::string db = store::kDefaultDbPath;
  std::string config;
  std::string log_level = "info";
  cdemo::dds::DdsOptions dds;
  std::size_t max_batch = 2048;
  int timeout_ms = 5000;
  int stop_timeout_ms = 5000;
  double max_rate = 5000;
  std::string teacher = "cli";
  std::optional<std::uint64_t> as_of;
  bool json = false;
  std::uint64_t id = 0;
  std::uint64_t revision = 0;
  std::uint64_t from = 0;
  std::uint64_t to = 0;
  std::string file;
  std::size_t limit = 0;
  bool create = false;
  std::uint64_t disk_reserve_mb = 16;
  bool remote = false;    // writes: through the store serving the domain, wherever it is
  bool db_given = false;  // --db (or a settings file's db =) was given
  int probe_ms = 1000;    // writes on the file: look this long for a store on the domain
  cdemo::store_app::BackendOptions backend;  // --backend sqlite|etcd and the etcd options
  std::string migrate_to;                    // migrate --to etcd|sqlite
};

// How a command opens the file.
enum class Access {
  kRead,    // read-only: never changes the file; missing or empty is an error
  kWrite,   // an existing database only
  kCreate,  // may create it (serving; import --create), not its folder unless serving
};

Result<core::DecisionConfig> decision_config(const Options& o) {
  return formats::decision_config_or_default(o.config);
}

Result<std::unique_ptr<store::StorageEngine>> open_store(const Options& o, Access access,
                                                         bool make_folder = false) {
  auto config = decision_config(o);
  if (!config) return config.error();
  if (o.backend.etcd()) {
    return cdemo::store_app::open_etcd(o.backend, config.value(), access != Access::kRead,
                                       access == Access::kCreate);
  }
  store::StoreOptions so;
  so.db_path = o.db;
  so.decision = config.value();
  so.read_only = access == Access::kRead;
  so.create_if_missing = access == Access::kCreate;
  so.create_folder = make_folder;
  so.disk_reserve_bytes = o.disk_reserve_mb << 20;
  auto opened = store::CorrectionStore::open(so);
  if (!opened) return opened.error();
  return std::unique_ptr<store::StorageEngine>(std::move(opened).value());
}

bool is_approval(const core::Correction& c) { return c.kind == core::CorrectionKind::kApproval; }

std::size_t approvals_in(const std::vector<core::Correction>& records) {
  return static_cast<std::size_t>(std::count_if(records.begin(), records.end(), is_approval));
}

std::string describe(const core::Correction& c) {
  return fmt::format("{:>6} rev {:>6} v{:<3} {:<17} {:<8} robot {:<3} teacher '{}'{}", c.id,
                     c.revision, c.version, core::to_string(c.point),
                     core::describe(c.point, c.choice), c.author_robot, c.teacher,
                     std::string(is_approval(c) ? " APPROVAL" : "") + (c.live ? "" : " RETRACTED"));
}

int fail(const std::string& message) {
  spdlog::error("{}", message);
  return 1;
}

int serve(const Options& o) {
  // SQLite: one server per file (its lock). etcd: any number of gateways; the head
  // compare of every commit keeps them from committing on the same head.
  std::optional<store::FileLock> file_lock;
  if (!o.backend.etcd()) {
    auto lock = store::FileLock::try_acquire(o.db);
    if (!lock) return fail(lock.error().message);
    if (!lock.value())
      return fail("another corrections_store is serving " + o.db + " (" + o.db + ".lock is held)");
    file_lock = std::move(std::move(lock).value());
  }
  auto opened = open_store(o, Access::kCreate, true);
  if (!opened) return fail("cannot open the store: " + opened.error().message);
  auto& db = *opened.value();
  spdlog::info("store {} at {}: revision {}, {} live corrections, schema {}", db.store_id(),
               o.backend.etcd() ? "etcd " + db.location() : o.db, db.revision(), db.live_count(),
               db.schema_version());
  // Before the participant, so that it also bounds the participant's teardown.
  std::optional<cdemo::util::ExitDeadline> deadline;
  cdemo::dds::Participant participant(o.dds, "corrections_store");
  cdemo::store_service::ServiceOptions service_options;
  service_options.max_batch = o.max_batch;
  service_options.admission.submissions_per_s = o.max_rate;
  service_options.admission.submission_burst = 2 * o.max_rate;
  {
    cdemo::store_service::StoreService service(participant, db, service_options);
    spdlog::info("serving on DDS domain {}", o.dds.domain_id);
    auto last_log = std::chrono::steady_clock::now();
    while (!cdemo::util::StopSignal::wait_for(std::chrono::milliseconds(200))) {
      if (std::chrono::steady_clock::now() - last_log >= std::chrono::seconds(10)) {
        const auto c = service.counters();
        spdlog::info(
            "status: revision {}, {} live, {} submissions ({} committed, {} duplicate, "
            "{} rejected) in {} batches",
            c.revision, c.live, c.submissions, c.committed, c.duplicates, c.rejected, c.batches);
        last_log = std::chrono::steady_clock::now();
      }
    }
    spdlog::info("stopping on signal {}", cdemo::util::StopSignal::signal_number());
    // Every acknowledged change is already committed, so past the budget an _exit
    // loses nothing; it keeps a stuck DDS teardown from ignoring SIGTERM.
    deadline.emplace(std::chrono::milliseconds(o.stop_timeout_ms), 3, "corrections_store");
    deadline->phase("stopping the commit thread");
    service.stop();
    deadline->phase("leaving DDS");
    const auto c = service.counters();
    if (c.batches > 0) {
      spdlog::info(
          "served {} submissions ({} committed) in {} transactions: {:.1f} per transaction "
          "(largest {}), {:.0f} us in each commit and {:.0f} us replying, on average",
          c.submissions, c.committed, c.batches,
          static_cast<double>(c.submissions) / static_cast<double>(c.batches), c.largest_batch,
          static_cast<double>(c.commit_ns_total) / 1e3 / static_cast<double>(c.batches),
          static_cast<double>(c.reply_ns_total) / 1e3 / static_cast<double>(c.batches));
    }
  }
  if (deadline) deadline->phase("checkpointing the database");
  // A third of the shutdown budget: a reader in the way makes it fail (exit 1, the
  // data still in the -wal) before the deadline would end the process (exit 3).
  if (auto checkpointed = db.checkpoint(std::chrono::milliseconds(o.stop_timeout_ms / 3));
      !checkpointed) {
    spdlog::error("final checkpoint failed: {}", checkpointed.error().message);
    spdlog::info("stopped at revision {} (not checkpointed)", db.revision());
    return 1;
  }
  spdlog::info("stopped at revision {}", db.revision());
  if (deadline) deadline->phase("deleting the DDS participant");
  return 0;
}

// The conflicting pairs among `live`: now, from the store's conflicts table (only
// those of the listed ones); as of an older revision, worked out from that live set.
Result<std::vector<std::pair<std::uint64_t, std::uint64_t>>> conflicts_of(
    const store::StorageEngine& db, const Options& o, const std::vector<core::Correction>& live) {
  if (o.as_of && *o.as_of < db.revision()) return db.conflict_pairs(live);
  if (o.limit == 0) return db.live_conflict_pairs();
  std::vector<std::uint64_t> ids;
  for (const auto& c : live) ids.push_back(c.id);
  if (ids.empty()) return std::vector<std::pair<std::uint64_t, std::uint64_t>>{};
  return db.live_conflict_pairs(ids);
}

int list(const Options& o) {
  auto opened = open_store(o, Access::kRead);
  if (!opened) return fail(opened.error().message);
  auto& db = *opened.value();
  auto live = db.live_at(o.as_of, o.limit);
  if (!live) return fail(live.error().message);
  const std::uint64_t at = o.as_of ? std::min(*o.as_of, db.revision()) : db.revision();
  if (o.json) {
    formats::CorrectionsFile file{at, live.value(), db.store_uuid(), {}};
    std::cout << formats::corrections_to_text(file);
    return 0;
  }
  auto pairs = conflicts_of(db, o, live.value());
  if (!pairs) return fail(pairs.error().message);
  std::map<std::uint64_t, std::set<std::uint64_t>> conflicts;
  for (const auto& [a, b] : pairs.value()) {
    conflicts[a].insert(b);
    conflicts[b].insert(a);
  }
  // Approvals are listed (marked APPROVAL) but never counted as corrections.
  const bool now = !o.as_of || *o.as_of >= db.revision();
  const std::size_t approvals_shown = approvals_in(live.value());
  const std::size_t corrections_shown = live.value().size() - approvals_shown;
  const auto counts = db.stats();
  const std::size_t live_total = now ? db.live_count() : corrections_shown;
  const std::size_t approval_total = now ? counts.live_approvals : approvals_shown;
  const std::size_t pair_total = now ? counts.conflict_pairs : pairs.value().size();
  std::cout << "revision " << at << ": " << live_total << " live corrections, " << pair_total
            << " conflicting pairs";
  if (approval_total > 0) std::cout << ", " << approval_total << " live approvals";
  if (live.value().size() < live_total + approval_total) {
    std::cout << " (first " << live.value().size() << " shown)";
  }
  std::cout << '\n';
  for (const auto& c : live.value()) {
    std::cout << describe(c);
    if (auto it = conflicts.find(c.id); it != conflicts.end()) {
      std::cout << "  CONFLICTS with";
      for (auto other : it->second) std::cout << ' ' << other;
    }
    std::cout << '\n';
  }
  return 0;
}

int show(const Options& o) {
  auto opened = open_store(o, Access::kRead);
  if (!opened) return fail(opened.error().message);
  auto history = opened.value()->history(o.id);
  if (!history) return fail(history.error().message);
  const auto& h = history.value();
  std::cout << core::to_string(h.back().kind) << " " << o.id << ": " << h.size() << " versions\n";
  std::cout << formats::state_to_json(h.back().state).dump() << '\n';
  for (const auto& c : h) std::cout << describe(c) << '\n';
  return 0;
}

int diff(const Options& o) {
  auto opened = open_store(o, Access::kRead);
  if (!opened) return fail(opened.error().message);
  auto entries = opened.value()->diff(o.from, o.to);
  if (!entries) return fail(entries.error().message);
  std::cout << "diff " << o.from << " -> " << o.to << ": " << entries.value().size()
            << " changed\n";
  for (const auto& e : entries.value()) {
    if (!e.before) {
      std::cout << "+ " << describe(*e.after) << '\n';
    } else if (!e.after) {
      std::cout << "- " << describe(*e.before) << '\n';
    } else {
      std::cout << "~ " << describe(*e.before) << "\n  -> " << describe(*e.after) << '\n';
    }
  }
  return 0;
}

int export_file(const Options& o) {
  auto opened = open_store(o, Access::kRead);
  if (!opened) return fail(opened.error().message);
  auto& db = *opened.value();
  auto live = db.live_at(o.as_of);
  if (!live) return fail(live.error().message);
  formats::CorrectionsFile file{o.as_of ? std::min(*o.as_of, db.revision()) : db.revision(),
                                live.value(),
                                db.store_uuid(),
                                {}};
  // Never onto the database or its side files (issue 26: `export c.db` replaced the
  // file the store was serving, and the next start found no database).
  if (auto written =
          formats::write_corrections_file(o.file, file, cdemo::util::database_paths(o.db));
      !written) {
    return fail(written.error().message);
  }
  const auto approvals = approvals_in(file.corrections);
  spdlog::info("exported {} corrections and {} approvals at revision {} to {}",
               file.corrections.size() - approvals, approvals, file.revision, o.file);
  return 0;
}

int stats(const Options& o) {
  auto opened = open_store(o, Access::kRead);
  if (!opened) return fail(opened.error().message);
  const auto s = opened.value()->stats();
  std::cout << "store id        " << s.store_id << "\nstore uuid      " << std::hex << s.store_uuid
            << std::dec << "\nschema version  " << s.schema_version << "\nrevision        "
            << s.revision << "\ncorrections     " << s.corrections << "\nlive            " << s.live
            << " (action " << s.live_action << ", dribble " << s.live_dribble
            << ")\nretracted       " << s.retracted << "\napprovals       " << s.approvals
            << " (live " << s.live_approvals << ", retracted " << s.approvals - s.live_approvals
            << ")\nrequests        " << s.requests << "\nconflict pairs  " << s.conflict_pairs
            << "\nfile bytes      " << s.file_bytes << "\nwal bytes       " << s.wal_bytes << '\n';
  return 0;
}

int check(const Options& o) {
  auto opened = open_store(o, Access::kRead);
  if (!opened) return fail(opened.error().message);
  const auto problems = opened.value()->check();
  for (const auto& p : problems) std::cout << "problem: " << p << '\n';
  const std::string where = o.backend.etcd() ? "etcd " + opened.value()->location() : o.db;
  if (!problems.empty()) return fail(where + ": " + std::to_string(problems.size()) + " problems");
  std::cout << where << ": ok, revision " << opened.value()->revision() << '\n';
  return 0;
}

// Sends `requests` to the store serving o.db over DDS, one at a time, and returns what
// it answered.
Result<std::vector<store::ChangeOutcome>> write_through_store(
    const Options& o, const std::vector<store::ChangeRequest>& requests) {
  std::vector<store::ChangeOutcome> outcomes;
  auto config = decision_config(o);
  if (!config) return config.error();
  cdemo::dds::Participant participant(o.dds, "corrections_store_cli");
  cdemo::store_client::ClientOptions client_options;
  // Supersede, retract and revert travel on cdemo/teacher_command (teacher identities
  // only); additions on cdemo/correction_submit.
  client_options.teacher_commands =
      std::any_of(requests.begin(), requests.end(),
                  [](const store::ChangeRequest& r) { return r.op != store::ChangeOp::kAdd; });
  std::optional<cdemo::store_client::StoreClient> client_holder;
  try {
    client_holder.emplace(participant, cdemo::dds::random_client_id(), config.value(),
                          client_options);
  } catch (const std::runtime_error& e) {
    return Error{std::string(e.what()) +
                 (client_options.teacher_commands && !o.dds.security_dir.empty()
                      ? " (supersede, retract and revert are teacher commands: this identity, " +
                            o.dds.security_dir + ", may not publish them)"
                      : "")};
  }
  auto& client = *client_holder;
  if (!client.wait_for_store(std::chrono::milliseconds(o.timeout_ms))) {
    return Error{(o.remote ? std::string("--remote: no corrections store")
                           : "the store holds " + o.db + ".lock but it is not") +
                 " reachable on DDS domain " + std::to_string(o.dds.domain_id) + " within " +
                 std::to_string(o.timeout_ms) + " ms"};
  }
  cdemo::util::Progress progress("submitting", requests.size(), requests.size() > 100);
  for (const auto& r : requests) {
    using cdemo::store_client::StoreClient;
    const auto s =
        r.op == store::ChangeOp::kAdd
            ? StoreClient::make_add(r.point, r.state, r.choice, r.author_robot, r.teacher, r.kind)
            : StoreClient::make_change(
                  cdemo::store_service::to_msg(r.op), r.target_id, r.target_revision,
                  r.op == store::ChangeOp::kSupersede ? std::optional<core::Choice>(r.choice)
                                                      : std::nullopt,
                  r.teacher);
    const auto reply = client.submit(s, std::chrono::milliseconds(o.timeout_ms));
    store::ChangeOutcome out;
    out.revision = reply.revision;
    out.correction_id = reply.correction_id;
    out.reason = reply.reason;
    out.conflicts = reply.conflicts;
    using S = cdemo::store_client::SubmitOutcome::Status;
    out.status = reply.status == S::kCommitted   ? store::ChangeOutcome::Status::kCommitted
                 : reply.status == S::kDuplicate ? store::ChangeOutcome::Status::kDuplicate
                 : reply.status == S::kRejected  ? store::ChangeOutcome::Status::kRejected
                                                 : store::ChangeOutcome::Status::kRetryLater;
    outcomes.push_back(out);
    progress.advance();
  }
  progress.finish();
  return outcomes;
}

int report_outcomes(const std::vector<store::ChangeRequest>& requests,
                    const std::vector<store::ChangeOutcome>& outcomes);

// The store serving the domain, if one answers within o.probe_ms (issue 12: an import
// on another host wrote to a local file while the real store ran on the domain).
struct ServedStore {
  std::uint32_t store_id = 0;
  std::uint64_t store_uuid = 0;
};
std::optional<ServedStore> probe_domain(const Options& o) {
  if (o.probe_ms <= 0) return std::nullopt;
  cdemo::dds::Participant participant(o.dds, "corrections_store_probe");
  cdemo::store_client::StoreStatusMonitor monitor(participant);
  if (!monitor.wait_reachable(std::chrono::milliseconds(o.probe_ms))) return std::nullopt;
  return ServedStore{monitor.store_id(), monitor.store_uuid()};
}

std::string hex(std::uint64_t v) {
  char text[20];
  std::snprintf(text, sizeof text, "%llx", static_cast<unsigned long long>(v));
  return text;
}

// --db given and its lock free: refuses when the store on the domain serves this very
// database from another host (writing here would fork it); says so when it serves
// another one, whose robots will not see this write.
Result<void> check_direct_write(const Options& o, std::uint64_t file_uuid) {
  const auto served = probe_domain(o);
  if (!served) return cdemo::ok_result();
  const std::string which = "store " + std::to_string(served->store_id) + " (database " +
                            hex(served->store_uuid) + ") on DDS domain " +
                            std::to_string(o.dds.domain_id);
  if (served->store_uuid == file_uuid && file_uuid != 0) {
    return Error{which + " serves " + o.db +
                 " from another host: writing the file here would fork it; give --remote to "
                 "write through that store"};
  }
  spdlog::warn("{} serves another database; writing {} directly, which its robots do not see",
               which, o.db);
  return cdemo::ok_result();
}

// A write on etcd: straight into the cluster, whatever gateways run (each commit's
// head compare orders it with theirs; they follow it and publish it).
int write_etcd(const Options& o, std::vector<store::ChangeRequest> requests) {
  auto opened = open_store(o, o.create ? Access::kCreate : Access::kWrite);
  if (!opened) return fail(opened.error().message);
  for (const auto& r : requests) {
    if (auto accepted = store::engine_accepts(*opened.value(), r); !accepted) {
      return fail(accepted.error().message + "; nothing was written");
    }
  }
  const std::uint64_t incarnation = cdemo::dds::random_incarnation();
  for (std::size_t i = 0; i < requests.size(); ++i) {
    requests[i].client_id = 1;
    requests[i].incarnation = incarnation;
    requests[i].request_id = i + 1;
  }
  // One change however many (an import is one revision range, visible at once).
  const auto outcomes = opened.value()->commit_as_one(requests);
  spdlog::info("wrote to etcd {}", opened.value()->location());
  return report_outcomes(requests, outcomes);
}

// A write: on the file when no store serves it, else through the store so that every
// robot sees it.
int write(const Options& o, std::vector<store::ChangeRequest> requests) {
  if (o.backend.etcd()) return write_etcd(o, std::move(requests));
  // Without --db, a store on the domain is the one meant (issue 12: an import on
  // another host wrote to a new local file while the real store ran).
  std::optional<ServedStore> served;
  if (!o.remote && !o.db_given) served = probe_domain(o);
  if (o.remote || served) {
    if (served) {
      spdlog::info(
          "store {} (database {}) serves DDS domain {}: writing through it (give --db "
          "to write a file instead)",
          served->store_id, hex(served->store_uuid), o.dds.domain_id);
    }
    auto through = write_through_store(o, requests);
    if (!through) return fail(through.error().message);
    return report_outcomes(requests, through.value());
  }
  // Never a new folder (issue 12: an import on the wrong host made a database there).
  if (const auto folder = std::filesystem::path(o.db).parent_path();
      !folder.empty() && !std::filesystem::is_directory(folder)) {
    return fail(o.db + ": no database exists here: the folder " + folder.string() +
                " does not exist (run this on the host of the running store, or give the "
                "right --db)");
  }
  auto lock = store::FileLock::try_acquire(o.db);
  if (!lock) return fail(lock.error().message);
  // The CLI on the file is one more client: its own incarnation, ids counted in it.
  const std::uint64_t incarnation = cdemo::dds::random_incarnation();
  std::vector<store::ChangeOutcome> outcomes;
  if (lock.value()) {
    auto opened = open_store(o, o.create ? Access::kCreate : Access::kWrite);
    if (!opened) {
      return fail(opened.error().message +
                  (o.create ? std::string()
                            : "; give --create to make a new database there, --remote to write "
                              "through the store serving the domain, or run this on the host "
                              "of the running store"));
    }
    if (o.db_given) {
      if (auto checked = check_direct_write(o, opened.value()->store_uuid()); !checked) {
        return fail(checked.error().message);
      }
    }
    for (std::size_t i = 0; i < requests.size(); ++i) {
      requests[i].client_id = 1;
      requests[i].incarnation = incarnation;
      requests[i].request_id = i + 1;
    }
    outcomes = opened.value()->commit_as_one(requests);
    if (auto checkpointed = opened.value()->checkpoint(); !checkpointed) {
      spdlog::error("{}", checkpointed.error().message);
      return 1;
    }
    spdlog::info("wrote {} directly (no store serves it)", o.db);
  } else {
    spdlog::info("a store is serving {}; writing through it on domain {}", o.db, o.dds.domain_id);
    auto through = write_through_store(o, requests);
    if (!through) return fail(through.error().message);
    outcomes = std::move(through).value();
  }
  return report_outcomes(requests, outcomes);
}

// Prints one line per request; 0 when all were committed (or already were).
int report_outcomes(const std::vector<store::ChangeRequest>& requests,
                    const std::vector<store::ChangeOutcome>& outcomes) {
  int failures = 0;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const auto& out = outcomes[i];
    const std::string what = std::string(store::to_string(requests[i].op));
    if (out.status == store::ChangeOutcome::Status::kCommitted ||
        out.status == store::ChangeOutcome::Status::kDuplicate) {
      std::cout << what << ": committed at revision " << out.revision << ", "
                << core::to_string(requests[i].kind) << " " << out.correction_id;
      if (!out.conflicts.empty()) {
        std::cout << ", CONFLICTS with";
        for (auto c : out.conflicts) std::cout << ' ' << c;
      }
      std::cout << '\n';
    } else {
      ++failures;
      std::cout << what << " #" << i + 1 << ": "
                << (out.status == store::ChangeOutcome::Status::kRejected ? "rejected: "
                                                                          : "not committed: ")
                << out.reason << '\n';
    }
  }
  return failures == 0 ? 0 : 1;
}

int import_file(const Options& o) {
  auto config = decision_config(o);
  if (!config) return fail(config.error().message);
  auto file = formats::read_corrections_file(o.file, config.value());
  if (!file) return fail(file.error().message);  // names the file, line and column
  std::vector<store::ChangeRequest> requests;
  for (const auto& c : file.value().corrections) {
    if (c.live) requests.push_back(store::add_request(c));
  }
  std::size_t approvals = 0;
  for (const auto& r : requests) approvals += r.kind == core::CorrectionKind::kApproval ? 1 : 0;
  spdlog::info("importing {} live corrections and {} approvals from {} as new ones",
               requests.size() - approvals, approvals, o.file);
  if (requests.empty()) return 0;
  return write(o, std::move(requests));
}

// The options every command shares: the file, the decision config, DDS, logs, writes.
void add_common_options(CLI::App& app, Options& o, std::string& log_file) {
  using cdemo::util::in_range;
  using cdemo::util::kMaxDomainId;
  app.add_option("--db", o.db, "database file (created if missing when serving)")
      ->capture_default_str();
  app.add_option("--config", o.config,
                 "decision config YAML (tau, slot count, ...); default: the paper's");
  app.add_option("--log-level", o.log_level, cdemo::util::kLogLevelHelp)->capture_default_str();
  cdemo::dds::add_dds_options(app, o.dds);
  app.add_option("--max-batch", o.max_batch, "most submissions per transaction")
      ->capture_default_str()
      ->check(in_range(std::size_t{1}, std::size_t{100000}));
  app.add_option("--timeout-ms", o.timeout_ms, "wait this long for the store's replies (writes)")
      ->capture_default_str()
      ->check(in_range(1, 600000));
  app.add_flag("--remote", o.remote,
               "writes (import, retract, revert, supersede): go through the store serving the "
               "DDS domain, wherever its database is");
  app.add_option("--probe-ms", o.probe_ms,
                 "writes on the file: first look this long for a store on the domain (0: do not "
                 "look)")
      ->capture_default_str()
      ->check(in_range(0, 600000));
  app.add_option("--disk-reserve-mb", o.disk_reserve_mb,
                 "refuse new work (retry later) when less than this is free beside the WAL")
      ->capture_default_str()
      ->check(in_range(0, 1000000));
  app.add_option("--log-file", log_file, "append the log to this file instead of stderr");
}

// Serving is the default command; its options stay on the top level so that a plain
// `corrections_store --stop-timeout-ms ...` takes them.
void add_serve_options(CLI::App& app, Options& o) {
  using cdemo::util::in_range;
  app.add_option("--stop-timeout-ms", o.stop_timeout_ms,
                 "after SIGINT/SIGTERM, exit (code 3) if stopping takes longer (serve)")
      ->capture_default_str()
      ->check(in_range(100, 600000));
  app.add_option("--max-rate", o.max_rate,
                 "submissions a second one DDS writer may make; beyond: retry later (serve)")
      ->capture_default_str()
      ->check(in_range(1.0, 1e7));
}

struct Subcommands {
  CLI::App* list = nullptr;
  CLI::App* show = nullptr;
  CLI::App* diff = nullptr;
  CLI::App* export_file = nullptr;
  CLI::App* import_file = nullptr;
  CLI::App* retract = nullptr;
  CLI::App* revert = nullptr;
  CLI::App* stats = nullptr;
  CLI::App* check = nullptr;
  CLI::App* status = nullptr;
  CLI::App* migrate = nullptr;
  double status_timeout_s = 5.0;
};

void add_subcommands(CLI::App& app, Options& o, Subcommands& c) {
  using cdemo::util::in_range;
  // Ids and revisions are SQLite's signed 64-bit integers.
  constexpr auto kMaxStored = static_cast<std::uint64_t>(INT64_MAX);
  const auto positive_id = in_range<std::uint64_t>(1, kMaxStored);
  const auto stored_integer = in_range<std::uint64_t>(0, kMaxStored);
  c.list = app.add_subcommand("list", "list the live corrections and their conflicts");
  c.list->add_option("--as-of", o.as_of, "as of this revision")->check(stored_integer);
  c.list->add_flag("--json", o.json, "print a corrections file instead");
  c.list->add_option("--limit", o.limit, "only the first N live corrections (by id); 0: all")
      ->capture_default_str();
  c.show = app.add_subcommand("show", "one correction with its history");
  c.show->add_option("id", o.id, "correction id")->required()->check(positive_id);
  c.diff = app.add_subcommand("diff", "what changed between two revisions");
  c.diff->add_option("from", o.from, "first revision")->required()->check(stored_integer);
  c.diff->add_option("to", o.to, "second revision")->required()->check(stored_integer);
  c.export_file = app.add_subcommand("export", "write the live set to a corrections file");
  c.export_file->add_option("file", o.file, "output JSON file")->required();
  c.export_file->add_option("--as-of", o.as_of, "as of this revision")->check(stored_integer);
  c.import_file = app.add_subcommand("import", "add every live correction of a corrections file");
  c.import_file->add_option("file", o.file, "input JSON file")
      ->required()
      ->check(CLI::ExistingFile);
  c.import_file->add_option("--teacher", o.teacher, "teacher id for the log")
      ->capture_default_str();
  c.import_file->add_flag("--create", o.create,
                          "create the database when none exists at --db (its folder must exist)");
  c.retract = app.add_subcommand("retract", "retract one correction");
  c.retract->add_option("id", o.id, "correction id")->required()->check(positive_id);
  c.retract->add_option("--teacher", o.teacher, "teacher id")->capture_default_str();
  c.revert = app.add_subcommand("revert",
                                "make the live set what it was at a revision (as new revisions)");
  c.revert->add_option("revision", o.revision, "revision to go back to")
      ->required()
      ->check(stored_integer);
  c.revert->add_option("--teacher", o.teacher, "teacher id")->capture_default_str();
  c.stats = app.add_subcommand("stats", "counts and sizes");
  c.check = app.add_subcommand("check", "integrity check of the file and its history");
  c.status = app.add_subcommand(
      "status", "health of the store serving the domain, over DDS (exit 0 healthy, 1 not, 2 none)");
  c.status->add_option("--timeout", c.status_timeout_s, "seconds to wait for the store's status")
      ->capture_default_str()
      ->check(in_range(0.1, 600.0));
  c.migrate = app.add_subcommand(
      "migrate",
      "copy the store between engines: the --db file into etcd, or etcd into a new --db");
  c.migrate->add_option("--to", o.migrate_to, "the engine to copy into")
      ->required()
      ->check(CLI::IsMember({"etcd", "sqlite"}));
}

store::ChangeRequest teacher_command(const Options& o, store::ChangeOp op) {
  store::ChangeRequest r;
  r.op = op;
  r.target_id = op == store::ChangeOp::kRetract ? o.id : 0;
  r.target_revision = op == store::ChangeOp::kRevert ? o.revision : 0;
  r.teacher = o.teacher;
  return r;
}

int run_command(const Subcommands& c, const Options& o) {
  if (c.list->parsed()) return list(o);
  if (c.show->parsed()) return show(o);
  if (c.diff->parsed()) return diff(o);
  if (c.export_file->parsed()) return export_file(o);
  if (c.import_file->parsed()) return import_file(o);
  if (c.stats->parsed()) return stats(o);
  if (c.check->parsed()) return check(o);
  if (c.status->parsed()) {
    const auto timeout = std::chrono::milliseconds(static_cast<long>(c.status_timeout_s * 1000));
    if (o.backend.etcd()) {
      auto config = decision_config(o);
      if (!config) return fail(config.error().message);
      const int engine = cdemo::store_app::print_etcd_status(o.backend, config.value());
      const int served = cdemo::store_app::print_status(o.dds, timeout);
      return std::max(engine, served);
    }
    return cdemo::store_app::print_status(o.dds, timeout);
  }
  if (c.migrate->parsed()) {
    auto config = decision_config(o);
    if (!config) return fail(config.error().message);
    return cdemo::store_app::migrate(o.backend, o.db, config.value(), o.migrate_to);
  }
  if (c.retract->parsed()) return write(o, {teacher_command(o, store::ChangeOp::kRetract)});
  if (c.revert->parsed()) return write(o, {teacher_command(o, store::ChangeOp::kRevert)});
  return serve(o);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "corrections_store: the team's versioned correction database, served over DDS.\n"
      "Without a subcommand it serves the database; the subcommands work on the file\n"
      "directly, or (for writes) through the running store."};
  Options o;
  std::string log_file;
  Subcommands commands;
  add_common_options(app, o, log_file);
  cdemo::store_app::add_backend_options(app, o.backend);
  app.set_config("--settings", "", "read these options from a TOML/INI file");
  app.require_subcommand(0, 1);
  app.fallthrough();
  (void)app.add_subcommand("serve", "serve the database over DDS (the default)");
  add_serve_options(app, o);
  add_subcommands(app, o, commands);
  if (const int bad = cdemo::util::refuse_bad_settings(app, argc, argv); bad != 0) return bad;
  CLI11_PARSE(app, argc, argv);
  o.db_given = app.get_option("--db")->count() > 0;
  if (auto logging = cdemo::util::init_logging("corrections_store", o.log_level, log_file);
      !logging) {
    std::fprintf(stderr, "corrections_store: %s\n", logging.error().message.c_str());
    return 2;
  }
  cdemo::util::StopSignal stop;
  try {
    return run_command(commands, o);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}
