<?xml version="1.0" encoding="UTF-8"?>
<!-- Template: robot + offboard computer on one LAN (or Wi-Fi). Copy, then replace the ALL-CAPS parts.
     Use: CYCLONEDDS_URI=file:///etc/divnav/cyclone.xml divnav launch deploy/layouts/robot_offboard.yaml
     - One named interface, unicast peers: Wi-Fi multicast is unreliable and a single non-multicast
       interface disables multicast anyway (dds-notes.md sec. 9, cyclonedds#819).
     - Socket buffers well above the largest sample (~2.9 MB Observation): raise the kernel caps first,
         sysctl -w net.core.rmem_max=33554432 net.core.wmem_max=8388608
       (min= makes startup fail loudly if the cap is too low, instead of retransmit storms later).
     - Wi-Fi: sysctl -w net.ipv4.ipfrag_time=3 net.ipv4.ipfrag_high_thresh=134217728 (ROS tuning guide).
     - LeaseDuration 2 s (about 3 periods at 1.6 Hz): a crashed stage is noticed in < 2 s
       (reliability-notes.md sec. 2); shorter leases cause false deaths on loaded 2-core machines. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="0">
    <General>
      <Interfaces>
        <NetworkInterface name="LAN_INTERFACE"/>   <!-- e.g. eth0, wlan0, enP8p1s0 -->
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>65000B</FragmentSize>
    </General>
    <Discovery>
      <Tag>${DIVNAV_DDS_TAG:-divnav-robot}</Tag>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="ROBOT_IP"/>      <!-- e.g. 192.168.1.10 -->
        <Peer address="OFFBOARD_IP"/>   <!-- e.g. 192.168.1.20 -->
      </Peers>
      <LeaseDuration>2s</LeaseDuration>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="16MiB"/>
      <SocketSendBufferSize min="2MiB"/>
      <!-- A reliable writer keeps every sample a matched reader has not acknowledged, and a dead
           reader stays matched until its lease ends. With Cyclone's adaptive default the limit
           starts near 30 kB, so one killed reader blocked dds_write for max_blocking_time and the
           sample was dropped for every live reader too (found by `divnav faults run --scenario
           kill-select`). Start at the full limit: a lease's worth of map windows fits. -->
      <Watermarks>
        <WhcHigh>16MiB</WhcHigh>
        <WhcHighInit>16MiB</WhcHighInit>
        <WhcAdaptive>false</WhcAdaptive>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
