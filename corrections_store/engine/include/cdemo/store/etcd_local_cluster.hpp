#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cdemo/store/etcd_client.hpp"
#include "cdemo/util/child_process.hpp"

// etcd members (Debian's etcd-server) on free loopback ports with their data in a
// folder of the caller's, for tests, benches and cdemo_experiment's own cluster.
// Stopped (SIGTERM, then SIGKILL) when the object goes.
namespace cdemo::store::etcd {

// A loopback port the kernel had free just now (bound to port 0 and closed).
[[nodiscard]] int free_loopback_port();

class LocalCluster {
 public:
  struct Options {
    int members = 1;
    std::int64_t quota_backend_bytes = 0;  // 0: etcd's default (2 GiB)
    std::string etcd_binary = "etcd";      // a path, or found on PATH
  };
  // Throws std::runtime_error when a member cannot be started.
  LocalCluster(std::string data_folder, Options options);
  ~LocalCluster();
  LocalCluster(const LocalCluster&) = delete;
  LocalCluster& operator=(const LocalCluster&) = delete;

  [[nodiscard]] std::vector<std::string> endpoints() const;
  [[nodiscard]] std::string endpoints_text() const;  // comma-separated
  [[nodiscard]] std::size_t size() const { return members_.size(); }
  // (Re)starts member i; `fresh` only for the first start of a new cluster.
  void start(std::size_t i, bool fresh = false);
  void kill(std::size_t i);  // SIGKILL, reaped
  void pause(std::size_t i);
  void resume(std::size_t i);
  [[nodiscard]] std::unique_ptr<Client> client(
      std::optional<std::size_t> only = {},
      std::chrono::milliseconds timeout = std::chrono::milliseconds(2000)) const;
  // Until a quorum answers a linearizable read (bounded).
  [[nodiscard]] bool wait_ready(
      std::chrono::milliseconds timeout = std::chrono::milliseconds(30000)) const;
  // The member that leads now, or nullopt.
  [[nodiscard]] std::optional<std::size_t> leader() const;

 private:
  struct Member {
    std::string name;
    int client_port = 0;
    int peer_port = 0;
    std::unique_ptr<util::ChildProcess> process;
    int starts = 0;
  };
  std::string folder_;
  Options options_;
  std::vector<Member> members_;
};

}  // namespace cdemo::store::etcd
