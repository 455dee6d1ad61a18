<?xml version="1.0" encoding="UTF-8"?>
<!-- pointguard's default Cyclone DDS configuration: loopback only.
     Used by the binary whenever CYCLONEDDS_URI is unset and by every test and benchmark.
     Discovery is unicast to 127.0.0.1: each process takes the first free participant index
     and probes the ports of indices 0..MaxAutoParticipantIndex, so up to 33 processes per
     domain find each other without multicast. To use a real network, see docs/ros2.md. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
