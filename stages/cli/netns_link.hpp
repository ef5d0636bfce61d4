#pragma once
// Two hosts on one machine, for tests and the two-host demo (SIMULATION of a robot and an
// offboard PC): network namespaces joined by a veth pair, each end with its own IPv4 address,
// and the means to cut the link (a partition) and to run a command or a thread inside one of
// them. Needs root (CAP_NET_ADMIN, CAP_SYS_ADMIN) and iproute2's `ip`.
#include <memory>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"

namespace divnav::cli {

struct NetnsLinkSpec {
  std::string ns_a;  ///< Namespace of end A ("": this process's own namespace).
  std::string ns_b;  ///< Namespace of end B (made; must not exist yet).
  std::string if_a = "dvr0", if_b = "dvo0";
  std::string addr_a = "10.214.0.1", addr_b = "10.214.0.2";  ///< A /24 each.
};

class NetnsLink {
 public:
  /// Makes the namespaces (ns_a too if named), the veth pair and the addresses, links up.
  /// kUnavailable (with the reason) where namespaces cannot be made here: not root, no `ip`.
  static Expected<std::unique_ptr<NetnsLink>> create(const NetnsLinkSpec& spec);
  /// Deletes the namespaces it made (the veth pair goes with them). Processes still inside keep
  /// their namespace alive: stop them first.
  ~NetnsLink();
  NetnsLink(const NetnsLink&) = delete;
  NetnsLink& operator=(const NetnsLink&) = delete;

  const NetnsLinkSpec& spec() const noexcept { return spec_; }
  /// End A set down (a partition: nothing passes either way) or up again; up returns once both
  /// ends have their carrier (bounded, 2 s).
  Status setLinkUp(bool up);
  /// {"ip", "netns", "exec", NS} for end A or B ({} for A in this process's namespace).
  std::vector<std::string> execPrefix(bool side_b) const;

  /// Deletes leftovers of runs that died: namespaces named `prefix`<pid> whose pid is gone.
  static void removeStale(const std::string& prefix);

 private:
  explicit NetnsLink(NetnsLinkSpec spec) : spec_(std::move(spec)) {}
  std::vector<std::string> ip(const std::string& ns, std::vector<std::string> args) const;
  Status waitCarrier() const;
  NetnsLinkSpec spec_;
  std::vector<std::string> made_;
};

/// The calling thread in the named network namespace until destroyed (then back where it was).
/// Threads it starts meanwhile (e.g. Cyclone's, at domain creation) stay in that namespace.
class NetnsScope {
 public:
  static Expected<std::unique_ptr<NetnsScope>> enter(const std::string& ns);
  ~NetnsScope();
  NetnsScope(const NetnsScope&) = delete;
  NetnsScope& operator=(const NetnsScope&) = delete;

 private:
  explicit NetnsScope(int home_fd) : home_fd_(home_fd) {}
  int home_fd_ = -1;
};

}  // namespace divnav::cli
