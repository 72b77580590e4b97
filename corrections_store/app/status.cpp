#include "status.hpp"

#include <cstdio>
#include <string>

#include "cdemo/store_client/store_client.hpp"

namespace cdemo::store_app {

int print_status(const dds::DdsOptions& options, std::chrono::milliseconds timeout) {
  dds::Participant participant(options, "corrections_store_status");
  store_client::StoreStatusMonitor monitor(participant);
  if (!monitor.wait_reachable(timeout)) {
    std::printf("unreachable: no corrections store on DDS domain %d within %lld ms\n",
                options.domain_id, static_cast<long long>(timeout.count()));
    return 2;
  }
  const std::string health = monitor.health();
  std::printf("store %u: %s, revision %llu, %u live corrections\n", monitor.store_id(),
              health.c_str(), static_cast<unsigned long long>(monitor.revision()),
              monitor.live_count());
  // Which gateway answered, and where it stores (an older store says nothing of it).
  if (const std::string engine = monitor.engine(); !engine.empty()) {
    std::printf("served by gateway %s: engine %s at %s%s\n", monitor.gateway().c_str(),
                engine.c_str(), monitor.location().c_str(),
                engine == "etcd" ? (monitor.quorum() ? ", its etcd quorum answering"
                                                     : ", its etcd quorum NOT answering")
                                 : "");
  }
  // Why, here and not only in the store's log (issue 26).
  if (const std::string reason = monitor.reason(); health != "healthy" && !reason.empty()) {
    std::printf("reason: %s\n", reason.c_str());
  }
  // A participant without credentials matches only stores without them, and one with
  // them only stores with them (allow_unauthenticated_participants is false), so this
  // command's own setting is the store's.
  if (options.security_dir.empty()) {
    std::printf("DDS Security: off (anyone on domain %d can read and write)\n", options.domain_id);
  } else {
    std::printf("DDS Security: on (%s)\n", options.security_dir.c_str());
  }
  return health == "healthy" ? 0 : 1;
}

}  // namespace cdemo::store_app
