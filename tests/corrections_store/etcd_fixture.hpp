#pragma once

#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cdemo/store/etcd_client.hpp"
#include "support/test_support.hpp"

// Real etcd members (Debian's etcd-server) on free loopback ports, with their data in
// the test's temporary folder; stopped (SIGKILL after a grace) when the object goes.
namespace cdemo::etcd_test {

using namespace std::chrono_literals;

#ifndef CDEMO_ETCD_SERVER
#define CDEMO_ETCD_SERVER ""
#endif

// Why etcd cannot run here, or nullopt when it can.
inline std::optional<std::string> etcd_unavailable() {
  const std::string server = CDEMO_ETCD_SERVER;
  if (server.empty()) return "no etcd server was found at configure time (deploy/install-deps.sh)";
  if (access(server.c_str(), X_OK) != 0) return server + " is not executable";
  return std::nullopt;
}

// A port the kernel had free just now (bound to port 0 and closed).
inline int free_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof(addr);
  if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    if (fd >= 0) close(fd);
    throw std::runtime_error("free_port: cannot bind a loopback socket");
  }
  const int port = ntohs(addr.sin_port);
  close(fd);
  return port;
}

class EtcdCluster {
 public:
  struct Options {
    int members = 1;
    std::int64_t quota_backend_bytes = 0;  // 0: etcd's default (2 GiB)
  };
  EtcdCluster(const test::TempDir& dir, Options options) : dir_(dir), options_(options) {
    for (int i = 0; i < options.members; ++i) {
      members_.push_back(Member{"m" + std::to_string(i), free_port(), free_port(), nullptr});
    }
    for (std::size_t i = 0; i < members_.size(); ++i) start(i, true);
  }
  ~EtcdCluster() {
    for (auto& m : members_) {
      if (m.process) {
        ::kill(m.process->pid(), SIGCONT);  // a paused member must see the SIGTERM
        m.process->terminate(2000ms);
      }
    }
  }
  EtcdCluster(const EtcdCluster&) = delete;
  EtcdCluster& operator=(const EtcdCluster&) = delete;

  [[nodiscard]] std::vector<std::string> endpoints() const {
    std::vector<std::string> out;
    for (const auto& m : members_) out.push_back("127.0.0.1:" + std::to_string(m.client_port));
    return out;
  }
  [[nodiscard]] std::string endpoints_text() const {
    std::string out;
    for (const auto& e : endpoints()) out += (out.empty() ? "" : ",") + e;
    return out;
  }
  [[nodiscard]] std::size_t size() const { return members_.size(); }

  // Starts member i again (after kill()), with its data kept.
  void start(std::size_t i, bool fresh = false) {
    auto& m = members_[i];
    std::string cluster;
    for (const auto& o : members_) {
      cluster += (cluster.empty() ? "" : ",") + o.name +
                 "=http://127.0.0.1:" + std::to_string(o.peer_port);
    }
    const std::string client = "http://127.0.0.1:" + std::to_string(m.client_port);
    const std::string peer = "http://127.0.0.1:" + std::to_string(m.peer_port);
    std::vector<std::string> args = {"--name",
                                     m.name,
                                     "--data-dir",
                                     dir_.file("etcd-" + m.name),
                                     "--listen-client-urls",
                                     client,
                                     "--advertise-client-urls",
                                     client,
                                     "--listen-peer-urls",
                                     peer,
                                     "--initial-advertise-peer-urls",
                                     peer,
                                     "--initial-cluster",
                                     cluster,
                                     "--initial-cluster-state",
                                     fresh ? "new" : "existing",
                                     "--initial-cluster-token",
                                     "cdemo-test",
                                     "--logger",
                                     "zap",
                                     "--log-level",
                                     "warn"};
    if (options_.quota_backend_bytes > 0) {
      args.push_back("--quota-backend-bytes");
      args.push_back(std::to_string(options_.quota_backend_bytes));
    }
    m.process = std::make_unique<test::ChildProcess>(
        CDEMO_ETCD_SERVER, args, dir_.file("etcd-" + m.name + "-" + std::to_string(m.starts++)));
  }
  // SIGKILL, reaped.
  void kill(std::size_t i) {
    if (members_[i].process) members_[i].process->stop(SIGKILL, 5000ms);
    members_[i].process.reset();
  }
  [[nodiscard]] bool running(std::size_t i) const { return members_[i].process != nullptr; }
  // SIGSTOP / SIGCONT: the member keeps its sockets but answers nothing (a pause, or,
  // for the others, as if it were cut off).
  void pause(std::size_t i) { ::kill(members_[i].process->pid(), SIGSTOP); }
  void resume(std::size_t i) { ::kill(members_[i].process->pid(), SIGCONT); }

  // A client of every member (or of member `only`).
  [[nodiscard]] std::unique_ptr<store::etcd::Client> client(
      std::optional<std::size_t> only = {}, std::chrono::milliseconds timeout = 2000ms) const {
    store::etcd::ClientOptions o;
    o.endpoints = only ? std::vector<std::string>{endpoints()[*only]} : endpoints();
    o.call_timeout = timeout;
    auto c = store::etcd::Client::connect(o);
    if (!c) throw std::runtime_error(c.error().message);
    return std::move(c).value();
  }

  // Waits until a quorum answers a linearizable read (bounded).
  [[nodiscard]] bool wait_ready(std::chrono::milliseconds timeout = 30s) const {
    auto c = client({}, 1000ms);
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (c->range("ready").status == store::etcd::CallStatus::kOk) return true;
      std::this_thread::sleep_for(100ms);
    }
    return false;
  }

  // The index of the member that leads now, or nullopt.
  [[nodiscard]] std::optional<std::size_t> leader() const {
    auto c = client({}, 1000ms);
    const auto statuses = c->status();
    for (std::size_t i = 0; i < statuses.size(); ++i) {
      if (statuses[i].answered && statuses[i].leader_id == statuses[i].member_id) return i;
    }
    return std::nullopt;
  }

 private:
  struct Member {
    std::string name;
    int client_port = 0;
    int peer_port = 0;
    std::unique_ptr<test::ChildProcess> process;
    int starts = 0;
  };
  const test::TempDir& dir_;
  Options options_;
  std::vector<Member> members_;
};

}  // namespace cdemo::etcd_test
