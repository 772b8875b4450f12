<?xml version="1.0" encoding="UTF-8"?>
<!-- grconv-edge's Cyclone DDS configuration for tests and the demo: loopback only, no multicast,
     unicast discovery to 127.0.0.1. Without explicit peers and ParticipantIndex=auto, discovery
     never happens with multicast off (checked with Cyclone 0.10.2). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" />
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <DontRoute>true</DontRoute>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1" />
      </Peers>
    </Discovery>
    <Internal>
      <!-- A peer's sample larger than this is discarded by Cyclone with a warning: the bound on what one
           message of a camera driver costs (the edge node takes images of up to 64 MiB, docs/edge.md "Bounds"). -->
      <MaxSampleSize>65MiB</MaxSampleSize>
    </Internal>
  </Domain>
</CycloneDDS>
