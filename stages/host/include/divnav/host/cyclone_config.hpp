#pragma once
/// @file cyclone_config.hpp
/// The Cyclone DDS config of one host of a layout, generated from the layout's `network:` map
/// instead of hand-editing deploy/cyclone/robot_lan.xml:
///
///   network:
///     socket_buffers: strict   # strict: min= (start fails if the kernel caps are lower);
///                              # best_effort: max= (take what the kernel allows)
///     lease_ms: 2000           # Discovery/LeaseDuration: how long peers trust a dead process
///     hosts:
///       robot:    {address: 192.168.1.10, interface: eth0}
///       offboard: {address: 192.168.1.20, interface: enp3s0}
///
/// The host's config: its one interface, multicast off, unicast peers = every host's address,
/// 64 KB fragments, 16 MiB receive / 2 MiB send socket buffers, the full 16 MiB writer history
/// from the start (docs/faults.md, kill-select), and the discovery tag from $DIVNAV_DDS_TAG.

#include <map>
#include <string>

#include <yaml-cpp/yaml.h>

#include "divnav/core/status.hpp"

namespace divnav::host {

struct HostAddress {
  std::string address;    ///< IPv4/IPv6 address or host name the other hosts reach it at.
  std::string interface;  ///< The network interface it uses (eth0, wlan0).
};

struct NetworkConfig {
  bool strict_buffers = true;
  int lease_ms = 2000;
  std::map<std::string, HostAddress> hosts;
};

/// Parses the `network:` map. Unknown keys, a host without address or interface, characters
/// that could break out of the XML, a lease outside 200 ms .. 60 s: kInvalidArgument.
Expected<NetworkConfig> parseNetworkConfig(const YAML::Node& node);

/// The Cyclone XML of `host` (kInvalidArgument if the network does not name it).
Expected<std::string> cycloneConfigXml(const NetworkConfig& network, const std::string& host);

}  // namespace divnav::host
