#include "cdemo/store/etcd_local_cluster.hpp"

#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace cdemo::store::etcd {

using namespace std::chrono_literals;

int free_loopback_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof(addr);
  if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    if (fd >= 0) close(fd);
    throw std::runtime_error("free_loopback_port: cannot bind a loopback socket");
  }
  const int port = ntohs(addr.sin_port);
  close(fd);
  return port;
}

namespace {

// `name` itself when it has a '/', else the first executable of that name on PATH.
std::string on_path(const std::string& name) {
  if (name.find('/') != std::string::npos) return name;
  const char* path = std::getenv("PATH");
  std::stringstream folders(path != nullptr ? path : "/usr/bin:/bin");
  for (std::string folder; std::getline(folders, folder, ':');) {
    const std::string candidate = folder + "/" + name;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  throw std::runtime_error(name +
                           " not found on PATH (deploy/install-deps.sh installs etcd-server)");
}

}  // namespace

LocalCluster::LocalCluster(std::string data_folder, Options options)
    : folder_(std::move(data_folder)), options_(std::move(options)) {
  options_.etcd_binary = on_path(options_.etcd_binary);
  for (int i = 0; i < options_.members; ++i) {
    members_.push_back(
        Member{"m" + std::to_string(i), free_loopback_port(), free_loopback_port(), nullptr, 0});
  }
  for (std::size_t i = 0; i < members_.size(); ++i) start(i, true);
}

LocalCluster::~LocalCluster() {
  for (auto& m : members_) {
    if (m.process) {
      ::kill(m.process->pid(), SIGCONT);  // a paused member must see the SIGTERM
      (void)m.process->terminate(2000ms);
    }
  }
}

std::vector<std::string> LocalCluster::endpoints() const {
  std::vector<std::string> out;
  for (const auto& m : members_) out.push_back("127.0.0.1:" + std::to_string(m.client_port));
  return out;
}

std::string LocalCluster::endpoints_text() const {
  std::string out;
  for (const auto& e : endpoints()) out += (out.empty() ? "" : ",") + e;
  return out;
}

void LocalCluster::start(std::size_t i, bool fresh) {
  auto& m = members_[i];
  std::string cluster;
  for (const auto& o : members_) {
    cluster +=
        (cluster.empty() ? "" : ",") + o.name + "=http://127.0.0.1:" + std::to_string(o.peer_port);
  }
  const std::string client = "http://127.0.0.1:" + std::to_string(m.client_port);
  const std::string peer = "http://127.0.0.1:" + std::to_string(m.peer_port);
  const std::string base = folder_ + "/etcd-" + m.name;
  std::vector<std::string> args = {"--name",
                                   m.name,
                                   "--data-dir",
                                   base,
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
                                   "cdemo-local",
                                   "--logger",
                                   "zap",
                                   "--log-level",
                                   "warn"};
  if (options_.quota_backend_bytes > 0) {
    args.push_back("--quota-backend-bytes");
    args.push_back(std::to_string(options_.quota_backend_bytes));
  }
  m.process = std::make_unique<util::ChildProcess>(options_.etcd_binary, args,
                                                   base + "-" + std::to_string(m.starts++));
}

void LocalCluster::kill(std::size_t i) {
  if (members_[i].process) (void)members_[i].process->stop(SIGKILL, 5000ms);
  members_[i].process.reset();
}

void LocalCluster::pause(std::size_t i) { ::kill(members_[i].process->pid(), SIGSTOP); }
void LocalCluster::resume(std::size_t i) { ::kill(members_[i].process->pid(), SIGCONT); }

std::unique_ptr<Client> LocalCluster::client(std::optional<std::size_t> only,
                                             std::chrono::milliseconds timeout) const {
  ClientOptions o;
  o.endpoints = only ? std::vector<std::string>{endpoints()[*only]} : endpoints();
  o.call_timeout = timeout;
  auto c = Client::connect(o);
  if (!c) throw std::runtime_error(c.error().message);
  return std::move(c).value();
}

bool LocalCluster::wait_ready(std::chrono::milliseconds timeout) const {
  auto c = client({}, 1000ms);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (c->range("ready").status == CallStatus::kOk) return true;
    std::this_thread::sleep_for(100ms);
  }
  return false;
}

std::optional<std::size_t> LocalCluster::leader() const {
  auto c = client({}, 1000ms);
  const auto statuses = c->status();
  for (std::size_t i = 0; i < statuses.size(); ++i) {
    if (statuses[i].answered && statuses[i].leader_id == statuses[i].member_id) return i;
  }
  return std::nullopt;
}

}  // namespace cdemo::store::etcd
