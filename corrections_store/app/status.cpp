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
  return health == "healthy" ? 0 : 1;
}

}  // namespace cdemo::store_app
