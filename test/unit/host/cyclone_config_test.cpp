// The per-host Cyclone config generated from a layout's network map (stages/host/cyclone_config):
// its contents, its checks, and that Cyclone itself accepts it.
#include "divnav/host/cyclone_config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include "divnav/dds/participant.hpp"
#include "divnav/host/launcher.hpp"

namespace divnav::host {
namespace {

const char* kNetwork =
    "{lease_ms: 1500, hosts: {robot: {address: 192.168.1.10, interface: eth0},"
    " offboard: {address: 192.168.1.20, interface: enp3s0}}}";

TEST(CycloneConfig, TheHostsInterfaceEveryPeerAndTheSettingsThatMatter) {
  auto n = parseNetworkConfig(YAML::Load(kNetwork));
  ASSERT_TRUE(n.hasValue()) << n.status().toString();
  auto xml = cycloneConfigXml(*n, "robot");
  ASSERT_TRUE(xml.hasValue()) << xml.status().toString();
  for (const char* part :
       {"<NetworkInterface name=\"eth0\"/>", "<Peer address=\"192.168.1.10\"/>",
        "<Peer address=\"192.168.1.20\"/>", "<AllowMulticast>false</AllowMulticast>",
        "<LeaseDuration>1500ms</LeaseDuration>", "<SocketReceiveBufferSize min=\"16MiB\"/>",
        "<WhcHighInit>16MiB</WhcHighInit>", "<WhcAdaptive>false</WhcAdaptive>",
        "<Tag>${DIVNAV_DDS_TAG:-divnav}</Tag>"}) {
    EXPECT_NE(xml->find(part), std::string::npos) << part << "\n" << *xml;
  }
  EXPECT_EQ(xml->find("enp3s0"), std::string::npos);  // the other host's interface is not ours
  EXPECT_NE(cycloneConfigXml(*n, "offboard")->find("name=\"enp3s0\""), std::string::npos);
  EXPECT_FALSE(cycloneConfigXml(*n, "nowhere"));
}

TEST(CycloneConfig, BadNetworkMapsAreRefused) {
  for (const char* bad :
       {"{hosts: {}}", "{hosts: {r: {address: 10.0.0.1}}}",
        "{hosts: {r: {address: '10.0.0.1\"/><Evil', interface: eth0}}}",
        "{hosts: {r: {address: 10.0.0.1, interface: averyveryverylongname0}}}",
        "{socket_buffers: huge, hosts: {r: {address: 10.0.0.1, interface: eth0}}}",
        "{lease_ms: 50, hosts: {r: {address: 10.0.0.1, interface: eth0}}}",
        "{hosts: {r: {address: 10.0.0.1, interface: eth0, mtu: 9000}}}"}) {
    SCOPED_TRACE(bad);
    EXPECT_EQ(parseNetworkConfig(YAML::Load(bad)).status().code(), ErrorCode::kInvalidArgument);
  }
}

TEST(CycloneConfig, CycloneAcceptsTheGeneratedFile) {
  auto n = parseNetworkConfig(
      YAML::Load("{socket_buffers: best_effort, hosts: {a: {address: 127.0.0.1, interface: lo}}}"));
  ASSERT_TRUE(n.hasValue()) << n.status().toString();
  auto xml = cycloneConfigXml(*n, "a");
  ASSERT_TRUE(xml.hasValue());
  const int id = 100 + static_cast<int>(::getpid() % 100);
  auto domain = dds::Domain::create(id, *xml);
  ASSERT_TRUE(domain.hasValue()) << domain.status().toString() << "\n" << *xml;
  EXPECT_TRUE(dds::Participant::create(id).hasValue());
}

TEST(CycloneConfig, ALayoutWithANetworkMapIsCheckedWhole) {
  const std::string net =
      "network: {hosts: {robot: {address: 10.0.0.1, interface: eth0}, offboard: {address: "
      "10.0.0.2, interface: eth0}}}, ";
  EXPECT_TRUE(parseLayout(YAML::Load("{" + net +
                                     "processes: [{name: a, host: robot, stages: []},"
                                     " {name: b, host: offboard, stages: []}]}"))
                  .hasValue());
  auto unknown =
      parseLayout(YAML::Load("{" + net + "processes: [{name: a, host: elsewhere, stages: []}]}"));
  EXPECT_NE(unknown.status().message().find("not in network.hosts"), std::string::npos);
  auto both = parseLayout(YAML::Load("{" + net +
                                     "dds: {config: x.xml}, processes: [{name: a, host: robot,"
                                     " stages: []}]}"));
  EXPECT_NE(both.status().message().find("remove dds.config"), std::string::npos);
  // Started per host only.
  LaunchOptions o;
  o.executable = "/bin/true";
  const Status s = runLayout(
      YAML::Load("{" + net +
                 "dds: {enabled: false}, processes: [{name: a, host: robot, stages: []}]}"),
      o);
  EXPECT_NE(s.message().find("--host"), std::string::npos) << s.toString();
}

}  // namespace
}  // namespace divnav::host
