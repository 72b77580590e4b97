#pragma once

#include <unistd.h>

#include <optional>
#include <string>

#include "cdemo/store/etcd_client.hpp"
#include "cdemo/store/etcd_local_cluster.hpp"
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

// The library's launcher with its data in the test's temporary folder.
class EtcdCluster : public store::etcd::LocalCluster {
 public:
  struct Options {
    int members = 1;
    std::int64_t quota_backend_bytes = 0;  // 0: etcd's default (2 GiB)
  };
  EtcdCluster(const test::TempDir& dir, Options options)
      : LocalCluster(dir.path().string(),
                     LocalCluster::Options{options.members, options.quota_backend_bytes,
                                           CDEMO_ETCD_SERVER}) {}
};

}  // namespace cdemo::etcd_test
