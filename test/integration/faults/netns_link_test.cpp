// Two hosts on one machine (stages/cli/netns_link.hpp): two network namespaces joined by a veth
// pair carry UDP between their addresses; the link set down carries nothing; both namespaces are
// gone once the link object is. Needs root (skipped otherwise).
#include "netns_link.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace divnav::cli {
namespace {

/// A UDP socket made in namespace `ns` (it stays there), bound to `addr`:`port`.
int udpSocketIn(const std::string& ns, const std::string& addr, int port) {
  auto scope = NetnsScope::enter(ns);
  if (!scope) return -1;
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  inet_pton(AF_INET, addr.c_str(), &a.sin_addr);
  if (fd >= 0 && bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

/// Sends one datagram from `from` to `to_addr`:`port`; true if `to` received it within 500 ms.
/// One try: a link that is up carries the first datagram (NetnsLink waits for the carrier on
/// both ends before it returns), a link that is down carries none.
bool passes(int from, int to, const std::string& to_addr, int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  inet_pton(AF_INET, to_addr.c_str(), &a.sin_addr);
  const char msg[] = "divnav";
  (void)sendto(from, msg, sizeof msg, 0, reinterpret_cast<sockaddr*>(&a), sizeof a);
  pollfd p{to, POLLIN, 0};
  if (poll(&p, 1, 500) != 1) return false;
  char buf[16];
  return recv(to, buf, sizeof buf, 0) == static_cast<ssize_t>(sizeof msg);
}

TEST(NetnsLink, CarriesUdpBetweenTheNamespacesUntilCutAndIsGoneAfterwards) {
  if (geteuid() != 0) GTEST_SKIP() << "network namespaces need root";
  NetnsLinkSpec spec;
  spec.ns_a = "dvtesta" + std::to_string(getpid());
  spec.ns_b = "dvtestb" + std::to_string(getpid());
  spec.addr_a = "10.215.0.1";
  spec.addr_b = "10.215.0.2";
  {
    auto link = NetnsLink::create(spec);
    if (!link && link.status().code() == ErrorCode::kUnavailable) {
      GTEST_SKIP() << link.status().toString();
    }
    ASSERT_TRUE(link) << link.status().toString();
    EXPECT_TRUE(std::filesystem::exists("/run/netns/" + spec.ns_a));
    EXPECT_TRUE(std::filesystem::exists("/run/netns/" + spec.ns_b));
    EXPECT_EQ((*link)->execPrefix(true),
              (std::vector<std::string>{"ip", "netns", "exec", spec.ns_b}));
    const int a = udpSocketIn(spec.ns_a, spec.addr_a, 47001);
    const int b = udpSocketIn(spec.ns_b, spec.addr_b, 47002);
    ASSERT_GE(a, 0);
    ASSERT_GE(b, 0);
    EXPECT_TRUE(passes(a, b, spec.addr_b, 47002));
    EXPECT_TRUE(passes(b, a, spec.addr_a, 47001));
    ASSERT_TRUE((*link)->setLinkUp(false));
    EXPECT_FALSE(passes(a, b, spec.addr_b, 47002));
    EXPECT_FALSE(passes(b, a, spec.addr_a, 47001));
    ASSERT_TRUE((*link)->setLinkUp(true));
    EXPECT_TRUE(passes(a, b, spec.addr_b, 47002));
    close(a);
    close(b);
  }
  EXPECT_FALSE(std::filesystem::exists("/run/netns/" + spec.ns_a));
  EXPECT_FALSE(std::filesystem::exists("/run/netns/" + spec.ns_b));
}

TEST(NetnsLink, EndBNeedsANamespaceOfItsOwn) {
  NetnsLinkSpec spec;
  spec.ns_a = "same";
  spec.ns_b = "same";
  auto link = NetnsLink::create(spec);
  ASSERT_FALSE(link);
  // Without root or ip the reason is that; with them, the spec itself is refused.
  EXPECT_TRUE(link.status().code() == ErrorCode::kInvalidArgument ||
              link.status().code() == ErrorCode::kUnavailable);
}

}  // namespace
}  // namespace divnav::cli
