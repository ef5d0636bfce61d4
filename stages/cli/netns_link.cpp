#include "netns_link.hpp"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "run_tool.hpp"

namespace divnav::cli {

namespace fs = std::filesystem;

std::vector<std::string> NetnsLink::ip(const std::string& ns, std::vector<std::string> args) const {
  std::vector<std::string> cmd = {"ip"};
  if (!ns.empty()) {
    cmd.push_back("-n");
    cmd.push_back(ns);
  }
  cmd.insert(cmd.end(), args.begin(), args.end());
  return cmd;
}

Expected<std::unique_ptr<NetnsLink>> NetnsLink::create(const NetnsLinkSpec& spec) {
  if (!haveTool("ip")) {
    return Status(ErrorCode::kUnavailable, "`ip` not found (apt install iproute2)");
  }
  if (geteuid() != 0) {
    return Status(ErrorCode::kUnavailable, "network namespaces need root (CAP_NET_ADMIN)");
  }
  if (spec.ns_b.empty() || spec.ns_b == spec.ns_a) {
    return Status(ErrorCode::kInvalidArgument, "netns link: end B needs a namespace of its own");
  }
  std::unique_ptr<NetnsLink> link(new NetnsLink(spec));
  for (const std::string& ns : {spec.ns_a, spec.ns_b}) {
    if (ns.empty()) continue;
    if (Status s = tool({"ip", "netns", "add", ns}); !s) {
      return Status(ErrorCode::kUnavailable, s.message());
    }
    link->made_.push_back(ns);
  }
  const std::string& a = spec.ns_a;
  const std::string& b = spec.ns_b;
  for (const auto& cmd : std::vector<std::vector<std::string>>{
           link->ip(a, {"link", "add", spec.if_a, "type", "veth", "peer", "name", spec.if_b,
                        "netns", b}),
           link->ip(a, {"addr", "add", spec.addr_a + "/24", "dev", spec.if_a}),
           link->ip(a, {"link", "set", spec.if_a, "up"}), link->ip(a, {"link", "set", "lo", "up"}),
           link->ip(b, {"addr", "add", spec.addr_b + "/24", "dev", spec.if_b}),
           link->ip(b, {"link", "set", spec.if_b, "up"}),
           link->ip(b, {"link", "set", "lo", "up"})}) {
    if (Status s = tool(cmd); !s) return Status(ErrorCode::kUnavailable, s.message());
  }
  if (Status s = link->waitCarrier(); !s) return s;
  return link;
}

NetnsLink::~NetnsLink() {
  // In reverse: B (which holds the far end) first. Deleting a namespace removes its veth end,
  // and with it the pair.
  for (auto it = made_.rbegin(); it != made_.rend(); ++it)
    (void)runTool({"ip", "netns", "del", *it});
  if (spec_.ns_a.empty()) (void)runTool({"ip", "link", "del", spec_.if_a});
}

Status NetnsLink::setLinkUp(bool up) {
  if (Status s = tool(ip(spec_.ns_a, {"link", "set", spec_.if_a, up ? "up" : "down"})); !s)
    return s;
  return up ? waitCarrier() : Status{};
}

Status NetnsLink::waitCarrier() const {
  // `ip link set up` returns before the kernel has the carrier on both veth ends; a datagram
  // sent meanwhile is dropped. Wait (bounded) until both ends report LOWER_UP.
  const auto lowerUp = [this](const std::string& ns, const std::string& ifname) {
    std::string out;
    return runTool(ip(ns, {"-o", "link", "show", "dev", ifname}), &out) == 0 &&
           out.find("LOWER_UP") != std::string::npos;
  };
  for (int i = 0; i < 200; ++i) {
    if (lowerUp(spec_.ns_a, spec_.if_a) && lowerUp(spec_.ns_b, spec_.if_b)) return Status{};
    ::usleep(10'000);
  }
  return Status(ErrorCode::kIo, "netns link: " + spec_.if_a + "/" + spec_.if_b +
                                    " has no carrier 2 s after `ip link set up`");
}

std::vector<std::string> NetnsLink::execPrefix(bool side_b) const {
  const std::string& ns = side_b ? spec_.ns_b : spec_.ns_a;
  if (ns.empty()) return {};
  return {"ip", "netns", "exec", ns};
}

void NetnsLink::removeStale(const std::string& prefix) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/run/netns", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.empty() || !std::all_of(digits.begin(), digits.end(), ::isdigit)) continue;
    const long pid = std::stol(digits);
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // still running
    (void)runTool({"ip", "netns", "del", name});
  }
}

Expected<std::unique_ptr<NetnsScope>> NetnsScope::enter(const std::string& ns) {
  const int home = ::open("/proc/thread-self/ns/net", O_RDONLY | O_CLOEXEC);
  if (home < 0) {
    return Status(ErrorCode::kUnavailable, "cannot open this thread's network namespace: " +
                                               std::string(std::strerror(errno)));
  }
  const std::string path = "/run/netns/" + ns;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    ::close(home);
    return Status(ErrorCode::kUnavailable,
                  "cannot open " + path + ": " + std::string(std::strerror(errno)));
  }
  const int rc = ::setns(fd, CLONE_NEWNET);
  const int err = errno;
  ::close(fd);
  if (rc != 0) {
    ::close(home);
    return Status(ErrorCode::kUnavailable, "setns(" + ns + "): " + std::string(std::strerror(err)));
  }
  return std::unique_ptr<NetnsScope>(new NetnsScope(home));
}

NetnsScope::~NetnsScope() {
  if (home_fd_ >= 0) {
    (void)::setns(home_fd_, CLONE_NEWNET);
    ::close(home_fd_);
  }
}

}  // namespace divnav::cli
