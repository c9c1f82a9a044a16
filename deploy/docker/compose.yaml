# rockex as containers: one model server (`compute`) serving two simulated
# rigs (`rig1-*`, `rig2-*`), one container per service, all on one docker
# bridge network with multicast discovery (cyclonedds-multicast.xml).
#
#   cd deploy/docker
#   ROCKEX_MODELS_DIR=/abs/models ROCKEX_MODEL=m.pb docker-compose up -d --build
#   docker-compose ps                       # health of every service
#   docker-compose exec rig1-recorder rockex campaign --no-spawn --trials 5 --out /recordings/campaign
#     (in the recorder: its /recordings is the rig's volume)
# Without Docker: deploy/docker/local-engine.sh (podman serving the Docker API);
# deploy/README.md.
#
# Groups are profiles (compute, rig1, rig2; the .env beside this file enables
# all three on a single host). Several hosts: run one group per host with the
# unicast override, e.g. on the compute host
#   COMPOSE_PROFILES=compute ROCKEX_PEER_RIG1=rig1.lan ROCKEX_PEER_RIG2=rig2.lan \
#     docker-compose -f compose.yaml -f compose.unicast.yaml up -d
# and on rig host 1
#   COMPOSE_PROFILES=rig1 ROCKEX_PEER_COMPUTE=compute.lan \
#     docker-compose -f compose.yaml -f compose.unicast.yaml up -d
# deploy/netns runs this same topology on network namespaces (and its test
# exercises both DDS configurations).

x-rockex: &rockex
  image: ${ROCKEX_IMAGE:-rockex:latest}
  # Every service builds the same image (cached after the first).
  build:
    context: ../..
    dockerfile: deploy/docker/Dockerfile
  restart: unless-stopped
  stop_grace_period: 10s
  init: true
  volumes:
    - soil-cache:/var/cache/rockex
  healthcheck: &health
    interval: 15s
    timeout: 10s
    retries: 3
    start_period: 30s

x-rig1-env: &rig1-env
  ROCKEX_RIG: rig1
  ROCKEX_DOMAIN: ${ROCKEX_DOMAIN:-0}
  ROCKEX_LOG_LEVEL: ${ROCKEX_LOG_LEVEL:-info}
  CYCLONEDDS_URI: ${ROCKEX_DDS_CONFIG:-file:///etc/rockex/cyclonedds-multicast.xml}
  ROCKEX_DDS_INTERFACE: ${ROCKEX_DDS_INTERFACE:-eth0}
  ROCKEX_PEER_COMPUTE: ${ROCKEX_PEER_COMPUTE:-localhost}

x-rig2-env: &rig2-env
  ROCKEX_RIG: rig2
  ROCKEX_DOMAIN: ${ROCKEX_DOMAIN:-0}
  ROCKEX_LOG_LEVEL: ${ROCKEX_LOG_LEVEL:-info}
  CYCLONEDDS_URI: ${ROCKEX_DDS_CONFIG:-file:///etc/rockex/cyclonedds-multicast.xml}
  ROCKEX_DDS_INTERFACE: ${ROCKEX_DDS_INTERFACE:-eth0}
  ROCKEX_PEER_COMPUTE: ${ROCKEX_PEER_COMPUTE:-localhost}

services:
  # --- compute node: the model server, for every rig on the domain ---
  compute:
    <<: *rockex
    profiles: [compute]
    command: >-
      rockex-model_server --model /models/${ROCKEX_MODEL:-model.pb}
      --server-id ${ROCKEX_SERVER_ID:-compute}
    environment:
      ROCKEX_DOMAIN: ${ROCKEX_DOMAIN:-0}
      ROCKEX_LOG_LEVEL: ${ROCKEX_LOG_LEVEL:-info}
      ROCKEX_SERVER_ID: ${ROCKEX_SERVER_ID:-compute}
      CYCLONEDDS_URI: ${ROCKEX_DDS_CONFIG:-file:///etc/rockex/cyclonedds-multicast.xml}
      ROCKEX_DDS_INTERFACE: ${ROCKEX_DDS_INTERFACE:-eth0}
      ROCKEX_PEER_RIG1: ${ROCKEX_PEER_RIG1:-localhost}
      ROCKEX_PEER_RIG2: ${ROCKEX_PEER_RIG2:-localhost}
    volumes:
      - ${ROCKEX_MODELS_DIR:-../../models}:/models:ro
    healthcheck:
      <<: *health
      test: ["CMD", "rockex-healthcheck", "model_server"]

  # --- rig1 ---
  rig1-mocap_bridge:
    <<: *rockex
    profiles: [rig1]
    command: rockex-mocap_bridge --port 1511 --bind-address 127.0.0.1
    environment: *rig1-env
    healthcheck:
      <<: *health
      test: ["CMD", "rockex-healthcheck", "mocap_bridge"]
  rig1-rig_sim:
    <<: *rockex
    profiles: [rig1]
    # Shares the bridge's network stack: NatNet goes over its loopback, as
    # from Motive on the rig's own mocap LAN.
    network_mode: service:rig1-mocap_bridge
    depends_on: [rig1-mocap_bridge]
    command: >-
      rockex-rig_sim --natnet-dest 127.0.0.1:1511
      --mocap-noise-m 0.0005 --mocap-noise-rad 0.002 ${ROCKEX_SIM_ARGS:-}
    environment: *rig1-env
    healthcheck:
      <<: *health
      test: ["CMD", "rockex-healthcheck", "rig_sim"]
  rig1-arm_driver:
    <<: *rockex
    profiles: [rig1]
    depends_on: [rig1-rig_sim]
    command: rockex-arm_driver --backend sim
    environment: *rig1-env
    healthcheck:
      <<: *health
      test: ["CMD", "rockex-healthcheck", "arm_driver"]
  rig1-estimator:
    <<: *rockex
    profiles: [rig1]
    command: rockex-estimator --wait-for-server-s 60
    environment: *rig1-env
    healthcheck:
      <<: *health
      test: ["CMD", "rockex-healthcheck", "estimator"]
  rig1-optimizer:
    <<: *rockex
    profiles: [rig1]
    # The approach, push and r_S that `rockex campaign` gives the optimizer it spawns.
    command: >-
      rockex-optimizer --controller ${ROCKEX_CONTROLLER:-gp}
      --approach-offset-x 0.25 --push-distance 0.22 --r-s 0.13
    environment: *rig1-env
    healthcheck:
      <<: *health
      test: ["CMD", "rockex-healthcheck", "optimizer"]
  rig1-recorder:
    <<: *rockex
    profiles: [rig1]
    command: rockex-recorder --out /recordings
    environment: *rig1-env
    volumes:
      - rig1-recordings:/recordings
    healthcheck:
      <<: *health
      test: ["CMD", "rockex-healthcheck", "recorder"]

  # --- rig2: the same services in partition rig/rig2 (NatNet on its own
  # port, so the two rigs may share a host network in the unicast variant) ---
  rig2-mocap_bridge:
    <<: *rockex
    profiles: [rig2]
    command: rockex-mocap_bridge --port 1512 --bind-address 127.0.0.1
    environment: *rig2-env
    healthcheck:
      <<: *health
      test: ["CMD", "rockex-healthcheck", "mocap_bridge"]
  rig2-rig_sim:
    <<: *rockex
    profiles: [rig2]
    network_mode: service:rig2-mocap_bridge
    depends_on: [rig2-mocap_bridge]
    command: >-
      rockex-rig_sim --natnet-dest 127.0.0.1:1512
      --mocap-noise-m 0.0005 --mocap-noise-rad 0.002 ${ROCKEX_SIM_ARGS:-}
    environment: *rig2-env
    healthcheck:
      <<: *health
      test: ["CMD", "rockex-healthcheck", "rig_sim"]
  rig2-arm_driver:
    <<: *rockex
    profiles: [rig2]
    depends_on: [rig2-rig_sim]
    command: rockex-arm_driver --backend sim
    environment: *rig2-env
    healthcheck:
      <<: *health
      test: ["CMD", "rockex-healthcheck", "arm_driver"]
  rig2-estimator:
    <<: *rockex
    profiles: [rig2]
    command: rockex-estimator --wait-for-server-s 60
    environment: *rig2-env
    healthcheck:
      <<: *health
      test: ["CMD", "rockex-healthcheck", "estimator"]
  rig2-optimizer:
    <<: *rockex
    profiles: [rig2]
    command: >-
      rockex-optimizer --controller ${ROCKEX_CONTROLLER:-gp}
      --approach-offset-x 0.25 --push-distance 0.22 --r-s 0.13
    environment: *rig2-env
    healthcheck:
      <<: *health
      test: ["CMD", "rockex-healthcheck", "optimizer"]
  rig2-recorder:
    <<: *rockex
    profiles: [rig2]
    command: rockex-recorder --out /recordings
    environment: *rig2-env
    volumes:
      - rig2-recordings:/recordings
    healthcheck:
      <<: *health
      test: ["CMD", "rockex-healthcheck", "recorder"]

networks:
  # One bridge: Cyclone's multicast discovery works across it.
  default:
    driver: bridge

volumes:
  soil-cache:
  rig1-recordings:
  rig2-recordings:
