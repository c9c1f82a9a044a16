<?xml version="1.0" encoding="UTF-8"?>
<!-- rockex on one Linux bridge (a docker bridge network, or the veth bridge of
     deploy/netns): SPDP discovery and data over multicast on one pinned
     interface. Cyclone expands ${VAR:-default} when it reads this file.
       ROCKEX_DDS_INTERFACE  interface to use (default eth0, a container's) -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${ROCKEX_DDS_INTERFACE:-eth0}" multicast="true"/>
      </Interfaces>
      <AllowMulticast>true</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>none</ParticipantIndex>
    </Discovery>
  </Domain>
</CycloneDDS>
