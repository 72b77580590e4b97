#pragma once

#include <CLI/CLI.hpp>

#include "cdemo/dds/participant.hpp"
#include "cdemo/util/cli_checks.hpp"

// The DDS options every program takes, in one place (issue 26: the block was written
// out in three mains). Header-only: the programs link CLI11, cdemo_dds does not.
namespace cdemo::dds {

inline void add_dds_options(CLI::App& app, DdsOptions& o) {
  app.add_option("--domain", o.domain_id, "DDS domain id")
      ->capture_default_str()
      ->check(util::in_range(0, util::kMaxDomainId));
  app.add_option("--qos-file", o.qos_file,
                 "Fast DDS XML profiles (default: deploy/qos/cdemo_qos.xml, or $CDEMO_QOS_FILE)");
  app.add_option("--participant-profile", o.participant_profile,
                 "participant profile: cdemo_loopback (one host) or cdemo_lan")
      ->capture_default_str();
  app.add_option("--partition", o.partition,
                 "DDS partition (teams sharing a domain; under security, one the permissions "
                 "grant)");
  app.add_option("--interface", o.interface,
                 "network interface for DDS: an IPv4 address or a name (eth0)");
  app.add_option("--security-dir", o.security_dir,
                 "DDS Security: folder with this identity's ca.pem, identity.pem, identity.key, "
                 "governance.p7s, permissions.p7s (default: none, security off)");
}

}  // namespace cdemo::dds
