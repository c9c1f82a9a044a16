<?xml version="1.0" encoding="UTF-8"?>
<!-- rockex across hosts (or any network without multicast): unicast SPDP to a
     fixed peer list. ParticipantIndex auto is required for peer discovery;
     each peer is probed on the ports of participant indices 0..Max, so Max
     must exceed the number of participants on one host (7 services per rig,
     plus CLI tools and health probes). List the peers on both sides: the
     compute host lists every rig host, each rig host lists the compute host.
     An unresolvable peer is skipped with a log line; unset ones fall back to
     localhost (this host's own other participants).
       ROCKEX_DDS_INTERFACE  interface to use (default eth0)
       ROCKEX_PEER_COMPUTE, ROCKEX_PEER_COMPUTE2 (a second model-server replica),
       ROCKEX_PEER_RIG1, ROCKEX_PEER_RIG2, ROCKEX_PEER_EXTRA
                             host names or IPv4 addresses of the other nodes -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${ROCKEX_DDS_INTERFACE:-eth0}"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="localhost"/>
        <Peer Address="${ROCKEX_PEER_COMPUTE:-localhost}"/>
        <Peer Address="${ROCKEX_PEER_COMPUTE2:-localhost}"/>
        <Peer Address="${ROCKEX_PEER_RIG1:-localhost}"/>
        <Peer Address="${ROCKEX_PEER_RIG2:-localhost}"/>
        <Peer Address="${ROCKEX_PEER_EXTRA:-localhost}"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
