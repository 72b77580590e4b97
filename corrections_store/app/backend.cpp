#include "backend.hpp"

#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#ifdef CDEMO_HAVE_ETCD
#include "cdemo/store/etcd_store.hpp"
#endif

namespace cdemo::store_app {

void add_backend_options(CLI::App& app, BackendOptions& o) {
  app.add_option("--backend", o.backend, "storage engine: sqlite (the --db file) or etcd")
      ->capture_default_str()
      ->check(CLI::IsMember({"sqlite", "etcd"}));
  app.add_option("--etcd-endpoints", o.etcd_endpoints,
                 "etcd members, comma-separated host:port (--backend etcd)")
      ->capture_default_str();
  app.add_option("--etcd-prefix", o.etcd_prefix,
                 "the team's key prefix in etcd, ending with '/' (--backend etcd)")
      ->capture_default_str();
  app.add_option("--etcd-ca", o.etcd_ca, "etcd client TLS: the CA certificate (PEM)");
  app.add_option("--etcd-cert", o.etcd_cert, "etcd client TLS: this client's certificate (PEM)");
  app.add_option("--etcd-key", o.etcd_key, "etcd client TLS: this client's key (PEM)");
  app.add_option("--etcd-user", o.etcd_user, "etcd user authentication: the user name");
  app.add_option("--etcd-password-file", o.etcd_password_file,
                 "etcd user authentication: a file holding the password");
  app.add_option("--etcd-timeout-ms", o.etcd_timeout_ms,
                 "deadline of one etcd call; past it the outcome is read back from the head")
      ->capture_default_str()
      ->check(CLI::Range(100, 600000));
}

#ifdef CDEMO_HAVE_ETCD

namespace {

Result<store::EtcdStoreOptions> etcd_options(const BackendOptions& o,
                                             const core::DecisionConfig& decision) {
  store::EtcdStoreOptions e;
  e.client.endpoints.clear();
  std::stringstream in(o.etcd_endpoints);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) e.client.endpoints.push_back(item);
  }
  e.client.ca_file = o.etcd_ca;
  e.client.cert_file = o.etcd_cert;
  e.client.key_file = o.etcd_key;
  e.client.user = o.etcd_user;
  if (!o.etcd_password_file.empty()) {
    std::ifstream file(o.etcd_password_file);
    if (!file) return Error{"--etcd-password-file " + o.etcd_password_file + ": cannot read"};
    std::getline(file, e.client.password);
  }
  e.client.call_timeout = std::chrono::milliseconds(o.etcd_timeout_ms);
  // An unknown outcome is read back for a few call deadlines (a leader election takes
  // 1-2 s); a member cut off from the quorum then fails in bounded time.
  e.resolve_timeout = 6 * e.client.call_timeout;
  e.prefix = o.etcd_prefix;
  e.decision = decision;
  return e;
}

}  // namespace

Result<std::unique_ptr<store::StorageEngine>> open_etcd(const BackendOptions& o,
                                                        const core::DecisionConfig& decision,
                                                        bool writable, bool create) {
  auto e = etcd_options(o, decision);
  if (!e) return e.error();
  e.value().read_only = !writable;
  e.value().create_if_missing = create;
  auto opened = store::EtcdStore::open(e.value());
  if (!opened) return opened.error();
  return std::unique_ptr<store::StorageEngine>(std::move(opened).value());
}

int print_etcd_status(const BackendOptions& o, const core::DecisionConfig& decision) {
  auto e = etcd_options(o, decision);
  if (!e) {
    std::cout << "etcd: " << e.error().message << '\n';
    return 1;
  }
  auto client = store::etcd::Client::connect(e.value().client);
  if (!client) {
    std::cout << "etcd: " << client.error().message << '\n';
    return 1;
  }
  std::size_t answered = 0;
  const auto members = client.value()->status();
  std::cout << "engine etcd, endpoints " << o.etcd_endpoints << ", prefix " << o.etcd_prefix
            << '\n';
  for (const auto& m : members) {
    if (!m.answered) {
      std::cout << "  " << m.endpoint << ": no answer (" << m.error << ")\n";
      continue;
    }
    ++answered;
    std::cout << "  " << m.endpoint << ": member " << std::hex << m.member_id << ", leader "
              << m.leader_id << std::dec << (m.member_id == m.leader_id ? " (this one)" : "")
              << ", term " << m.raft_term << ", backend " << m.db_size << " bytes";
    for (const auto& a : m.alarms) std::cout << ", " << a;
    std::cout << '\n';
  }
  // A linearizable read answers only through a leader that a quorum follows.
  auto head = client.value()->range(o.etcd_prefix + "head");
  const bool quorum = head.status == store::etcd::CallStatus::kOk;
  std::cout << "quorum " << (quorum ? "answers" : "does NOT answer: " + head.message) << " ("
            << answered << " of " << members.size() << " named members answered)\n";
  if (!quorum) return 1;
  if (head.kvs.empty()) {
    std::cout << "no corrections store under " << o.etcd_prefix << '\n';
    return 1;
  }
  auto opened = open_etcd(o, decision, false, false);
  if (!opened) {
    std::cout << "store: " << opened.error().message << '\n';
    return 1;
  }
  std::cout << "store " << opened.value()->store_id() << ": revision " << opened.value()->revision()
            << ", " << opened.value()->live_count() << " live corrections\n";
  return 0;
}

namespace {

Result<void> copy(const store::StorageEngine& from, store::StorageEngine& to) {
  std::vector<store::StoredVersion> versions;
  std::vector<store::StoredRequest> requests;
  try {
    from.each_version(0, [&](const store::StoredVersion& v) { versions.push_back(v); });
    from.each_request([&](const store::StoredRequest& r) { requests.push_back(r); });
  } catch (const std::exception& e) {
    return Error{"reading " + from.location() + ": " + e.what()};
  }
  spdlog::info("migrate: {} versions and {} request records from {} {} to {} {}", versions.size(),
               requests.size(), from.engine_name(), from.location(), to.engine_name(),
               to.location());
  if (auto* etcd = dynamic_cast<store::EtcdStore*>(&to)) {
    return etcd->append_migrated(versions, requests, from.store_id(), from.store_uuid());
  }
  auto* sqlite = dynamic_cast<store::CorrectionStore*>(&to);
  if (sqlite == nullptr) return Error{"migrate: unknown target engine"};
  return sqlite->append_migrated(versions, requests, from.store_id(), from.store_uuid());
}

Result<std::unique_ptr<store::StorageEngine>> open_sqlite(const std::string& path,
                                                          const core::DecisionConfig& decision,
                                                          bool create) {
  store::StoreOptions so;
  so.db_path = path;
  so.decision = decision;
  so.read_only = !create;
  so.create_if_missing = create;
  so.create_folder = false;
  auto opened = store::CorrectionStore::open(so);
  if (!opened) return opened.error();
  return std::unique_ptr<store::StorageEngine>(std::move(opened).value());
}

}  // namespace

int migrate(const BackendOptions& o, const std::string& db_path,
            const core::DecisionConfig& decision, const std::string& to) {
  const bool to_etcd = to == "etcd";
  if (!to_etcd) {
    std::error_code ec;
    if (std::filesystem::exists(db_path, ec)) {
      spdlog::error("migrate --to sqlite: {} exists; migrate into a new file", db_path);
      return 1;
    }
  } else if (auto lock = store::FileLock::try_acquire(db_path); lock && !lock.value()) {
    spdlog::error("migrate: a corrections_store is serving {}; stop it first", db_path);
    return 1;
  }
  auto source =
      to_etcd ? open_sqlite(db_path, decision, false) : open_etcd(o, decision, false, false);
  if (!source) {
    spdlog::error("migrate: the source: {}", source.error().message);
    return 1;
  }
  auto target = to_etcd ? open_etcd(o, decision, true, true) : open_sqlite(db_path, decision, true);
  if (!target) {
    spdlog::error("migrate: the target: {}", target.error().message);
    return 1;
  }
  if (auto copied = copy(*source.value(), *target.value()); !copied) {
    spdlog::error("{}", copied.error().message);
    return 1;
  }
  // Read the target back as a fresh open would, and compare.
  target.value().reset();
  auto reread =
      to_etcd ? open_etcd(o, decision, false, false) : open_sqlite(db_path, decision, false);
  if (!reread) {
    spdlog::error("migrate: reopening the target: {}", reread.error().message);
    return 1;
  }
  const auto problems = reread.value()->check();
  for (const auto& p : problems) std::cout << "problem: " << p << '\n';
  auto a = source.value()->live_at();
  auto b = reread.value()->live_at();
  const bool same = a && b && reread.value()->revision() == source.value()->revision() &&
                    a.value().size() == b.value().size();
  if (!problems.empty() || !same) {
    spdlog::error("migrate: the target does not match the source");
    return 1;
  }
  std::cout << "migrated revision " << reread.value()->revision() << " ("
            << reread.value()->live_count() << " live corrections) to "
            << reread.value()->engine_name() << " " << reread.value()->location() << '\n';
  return 0;
}

#else

Result<std::unique_ptr<store::StorageEngine>> open_etcd(const BackendOptions&,
                                                        const core::DecisionConfig&, bool, bool) {
  return Error{
      "--backend etcd: this corrections_store was built without the etcd engine "
      "(install libgrpc++-dev, protobuf-compiler-grpc and golang-etcd-server-dev)"};
}

int print_etcd_status(const BackendOptions& o, const core::DecisionConfig& d) {
  auto opened = open_etcd(o, d, false, false);
  std::cout << opened.error().message << '\n';
  return 1;
}

int migrate(const BackendOptions& o, const std::string&, const core::DecisionConfig& d,
            const std::string&) {
  auto opened = open_etcd(o, d, false, false);
  spdlog::error("{}", opened.error().message);
  return 1;
}

#endif

}  // namespace cdemo::store_app
