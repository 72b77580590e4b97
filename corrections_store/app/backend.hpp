#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "cdemo/core/decision_config.hpp"
#include "cdemo/core/result.hpp"
#include "cdemo/store/store.hpp"

// The storage engine behind corrections_store (docs/store.md, "Storage engines"):
// --backend sqlite (the default: the --db file) or etcd (--etcd-endpoints, a key
// prefix, client TLS and user auth). Also `migrate` and the etcd part of `status`.
namespace cdemo::store_app {

struct BackendOptions {
  std::string backend = "sqlite";
  std::string etcd_endpoints = "127.0.0.1:2379";  // comma-separated host:port
  std::string etcd_prefix = "/cdemo/store/";
  std::string etcd_ca;
  std::string etcd_cert;
  std::string etcd_key;
  std::string etcd_user;
  std::string etcd_password_file;  // the password, from a file (not the command line)
  int etcd_timeout_ms = 5000;
  [[nodiscard]] bool etcd() const { return backend == "etcd"; }
};

void add_backend_options(CLI::App& app, BackendOptions& o);

// Opens the etcd engine. `writable`: commits allowed; `create`: make the store under
// the prefix when there is none (serving, import --create, migrate).
[[nodiscard]] Result<std::unique_ptr<store::StorageEngine>> open_etcd(
    const BackendOptions& o, const core::DecisionConfig& decision, bool writable, bool create);

// `status` on etcd: each endpoint's answer, the leader, whether a quorum answers and
// the store's head. Exit 0 with a quorum and a store, 1 otherwise.
[[nodiscard]] int print_etcd_status(const BackendOptions& o, const core::DecisionConfig& decision);

// `migrate --to etcd|sqlite`: copies the other engine's store (every version with its
// id, version, revision, author and teacher, and every request record) into an empty
// one of `to`, then checks both and compares their live sets.
[[nodiscard]] int migrate(const BackendOptions& o, const std::string& db_path,
                          const core::DecisionConfig& decision, const std::string& to);

}  // namespace cdemo::store_app
