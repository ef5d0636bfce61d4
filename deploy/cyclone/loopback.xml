<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS 0.10 config for tests and single-host runs: loopback only, isolated by a discovery tag.
     Use: CYCLONEDDS_URI=file://$PWD/deploy/cyclone/loopback.xml DIVNAV_DDS_TAG=run-$$ divnav ...
     (or pass the text to dds_create_domain, as the integration tests do).
     - lo has no MULTICAST flag: discovery is unicast to the peer 127.0.0.1 (dds-notes.md sec. 6).
     - Big fragments and buffers for multi-MB samples (Observation ~2.9 MB): dds-notes.md sec. 4, 9.
       The kernel caps socket buffers at net.core.rmem_max/wmem_max; max= asks for more without
       failing when the cap is lower (min= would fail).
     - Participants of different tags never match, so concurrent test runs on one host do not see
       each other; ${VAR:-default} is expanded by Cyclone from the environment. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>65000B</FragmentSize>
    </General>
    <Discovery>
      <Tag>${DIVNAV_DDS_TAG:-divnav}</Tag>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <!-- How long peers trust this process after it dies: short, so a crashed stage is noticed. -->
      <LeaseDuration>3s</LeaseDuration>
    </Discovery>
    <Internal>
      <SocketReceiveBufferSize min="default" max="16MiB"/>
      <SocketSendBufferSize min="default" max="2MiB"/>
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
