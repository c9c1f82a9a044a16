# Override for several hosts without multicast between them: every container
# on its host's network, Cyclone with unicast peers (cyclonedds-unicast.xml).
#   docker-compose -f compose.yaml -f compose.unicast.yaml up -d
# Set on each host (an .env file beside these works too):
#   COMPOSE_PROFILES      the groups this host runs: compute | rig1 | rig2 | ...
#   ROCKEX_DDS_INTERFACE  the host's interface towards the other nodes (eth0)
#   ROCKEX_PEER_COMPUTE   (rig hosts) the compute host's name or address
#   ROCKEX_PEER_RIG1, ROCKEX_PEER_RIG2  (compute host) the rig hosts
# DDS Security is on between hosts (issue 20): every service authenticates
# with its own identity from the PKI of `rockex security init`, mounted
# read-only (the same as compose.secure.yaml; give each host only the
# identities it runs, deploy/README.md "Security"):
#   ROCKEX_SECURITY_DIR   the PKI directory on this host (required)
# Plain DDS between hosts, where every machine on the network may command an
# arm, has to be asked for: ROCKEX_COMPOSE_SECURITY= (empty) and any
# directory as ROCKEX_SECURITY_DIR. (Its own name: a ROCKEX_SECURITY
# exported on the host for the CLI never reaches the containers.)
x-unicast: &unicast
  network_mode: host
  environment: &unicast-env
    CYCLONEDDS_URI: ${ROCKEX_DDS_CONFIG:-file:///etc/rockex/cyclonedds-unicast.xml}
    ROCKEX_SECURITY: ${ROCKEX_COMPOSE_SECURITY-/etc/rockex/security}
  volumes:
    - ${ROCKEX_SECURITY_DIR:?set ROCKEX_SECURITY_DIR to this host's PKI directory (rockex security init; plain DDS between hosts - ROCKEX_COMPOSE_SECURITY= and any directory)}:/etc/rockex/security:ro

services:
  compute: *unicast
  rig1-mocap_bridge: *unicast
  rig1-rig_sim: *unicast
  rig1-arm_driver: *unicast
  rig1-estimator: *unicast
  rig1-optimizer: *unicast
  rig1-recorder: *unicast
  rig2-mocap_bridge: *unicast
  rig2-rig_sim: *unicast
  rig2-arm_driver: *unicast
  rig2-estimator: *unicast
  rig2-optimizer: *unicast
  rig2-recorder: *unicast
