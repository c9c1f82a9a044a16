#!/bin/sh
# Container health probe: `rockex-healthcheck SERVICE` exits 0 when the
# service is visible on DDS doing its job, 1 otherwise. Uses the container's
# own ROCKEX_DOMAIN, ROCKEX_RIG and CYCLONEDDS_URI, so it sees what the
# service sees. Probes, cheapest signal that proves the service is live:
#   model_server  its own ModelStatus (server id ROCKEX_SERVER_ID) says ready
#   arm_driver    a BucketState heartbeat (1 s at rest) arrives
#   rig_sim       a writer of rr/SimReset in partition rig/<rig>
#   mocap_bridge  a writer of RockPose in rig/<rig>
#   estimator     a writer of RockEstimate in rig/<rig>
#   optimizer     a writer of ControllerState in rig/<rig>
#   recorder      a reader of EpisodeEvent in rig/<rig> and a writable output directory
set -u
service=${1:?usage: rockex-healthcheck SERVICE}
rig=${ROCKEX_RIG:-rig1}
rockex=${ROCKEX_CLI:-rockex}

# How long `rockex topics` listens: under DDS Security it must also finish
# the authentication handshake with every participant first (1 s was seen to
# miss one on a loaded 2-core machine).
wait_s=${ROCKEX_HEALTH_WAIT_S:-2}
[ -z "${ROCKEX_SECURITY:-}" ] || wait_s=${ROCKEX_HEALTH_WAIT_S:-5}

# endpoints TOPIC PARTITION writers|readers: the count `rockex topics` reports.
endpoints() {
  "$rockex" --log-level error topics --json --wait "$wait_s" 2>/dev/null |
    tr -d '[]' | sed 's/},{/}\n{/g' |
    grep -F "\"partition\":\"$2\"" | grep -F "\"topic\":\"$1\"" |
    sed -n "s/.*\"$3\":\([0-9]*\).*/\1/p" | head -n 1
}
has() {
  n=$(endpoints "$1" "$2" "$3")
  [ -n "$n" ] && [ "$n" -ge 1 ]
}

case "$service" in
  model_server)
    id=${ROCKEX_SERVER_ID:?ROCKEX_SERVER_ID is not set}
    "$rockex" --log-level error echo ModelStatus --timeout 3 2>/dev/null |
      grep -F "\"server_id\":\"$id\"" | grep -q '"ready":true' ;;
  arm_driver)
    "$rockex" --log-level error echo BucketState --volatile --count 1 --timeout 4 >/dev/null 2>&1 ;;
  rig_sim) has rr/SimReset "rig/$rig" writers ;;
  mocap_bridge) has RockPose "rig/$rig" writers ;;
  estimator) has RockEstimate "rig/$rig" writers ;;
  optimizer) has ControllerState "rig/$rig" writers ;;
  recorder)
    [ -w "${ROCKEX_RECORD_DIR:-/recordings}" ] && has EpisodeEvent "rig/$rig" readers ;;
  *) echo "rockex-healthcheck: unknown service '$service'" >&2; exit 2 ;;
esac
