#!/usr/bin/env bash
# The deploy/docker topology on Linux network namespaces, on one machine: a
# `compute` node (model server) and one node per rig (rig_sim, arm_driver,
# mocap_bridge, estimator, optimizer, optionally recorder), each node a
# network namespace with its own loopback and one veth into a bridge that
# lives in a namespace of its own (nothing touches the host's network). DDS
# runs over the veths with deploy/docker's Cyclone configs (multicast, or
# unicast peers), secured with DDS Security unless --insecure (every service
# its own identity of a PKI made for the run). Needs root and iproute2.
#
#   rockex-netns.sh run [options]       set up, start, run campaigns on every rig concurrently, tear down
#   rockex-netns.sh run --hold ...      set up, start, wait for Ctrl-C (use `exec` meanwhile), tear down
#   rockex-netns.sh exec ID NODE CMD..  run CMD in node NODE of the running topology ID
#   rockex-netns.sh cleanup [ID]        remove what runs left behind (every stale one, or ID)
#
# run options:
#   --id ID              run id (namespaces rockex-ID-<node>); default: unique per run
#   --out DIR            logs and results (default /tmp/rockex-netns/ID/out)
#   --rigs "rig1 rig2"   rig nodes
#   --model FILE         trained model for the model server (required for --controller gp,
#                        and for the estimator with scripted)
#   --train              no model: collect 6 small-pit episodes in the compute node and train one
#   --controller C       gp | scripted (default gp)
#   --trials N           capture trials per rig (default 2)
#   --max-steps N        optimizer step limit per episode (default 80)
#   --trial-timeout S    campaign --trial-timeout (default 300)
#   --dds multicast|unicast   Cyclone config (default multicast)
#   --domain D           DDS domain id (default 0: the namespaces are private)
#   --record             run a recorder per rig (MCAP under OUT/<rig>/recordings)
#   --monitor            record every RockPose seen in each rig's partition (OUT/<rig>/RockPose.jsonl),
#                        and 20 of the next rig's, heard from this rig's node (RockPose.from-<rig>.jsonl)
#   --bin DIR            rockex binaries (default: ROCKEX_BIN or build/bin)
#   --cache-dir DIR      rig_sim settled-soil cache (default /tmp/rockex-soil-cache)
#   --hold               after start, wait for SIGINT/SIGTERM instead of running campaigns
#   --security DIR|auto  DDS Security (the default: auto): every service its own identity from
#                        the PKI in DIR (`rockex security init --rigs <the rigs> --domain <D>`),
#                        or auto: a new PKI for this run in STATE/pki, removed with the run;
#                        a participant without an identity of it sees nothing
#   --insecure           no DDS Security: plain DDS, any participant on the bridge may command an arm
#   --extra-nodes "a b"  more nodes on the bridge (10.77.0.21, .22, ...) with no service in them,
#                        for visitors (`exec ID a CMD`; `env -u ROCKEX_SECURITY CMD` runs it plain)
#   --replicas N         model-server replicas, one per node compute, compute2, ... (default 1);
#                        clients pick a live one and fail over (pids in STATE/pids/<node>.model_server)
# Each rig's rock is NatNet body <rig index> (rig1: 1, rig2: 2), so a sample of
# one rig in another's partition is recognisable.
# Exit status of run: 0 when every rig's campaign wrote summary.json, else 1.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
state_root=${ROCKEX_NETNS_STATE:-/tmp/rockex-netns}
subnet=10.77.0   # private to the run's own namespaces, so runs may share it

log() { echo "rockex-netns${id:+ $id}: $*" >&2; }
die() { log "error: $*"; exit 1; }

ns_name() { echo "rockex-$1-$2"; }   # ns_name ID NODE

# --- teardown -----------------------------------------------------------------

# kill_pids SIGNAL PID...: signal those still alive.
kill_pids() {
  local sig=$1; shift
  local p
  for p in "$@"; do kill "-$sig" "$p" 2>/dev/null || true; done
}
# wait_pids SECONDS PID...: until all have exited; returns 1 on timeout.
wait_pids() {
  local deadline=$(( $(date +%s%N) + ${1%.*} * 1000000000 )); shift
  local p alive
  while :; do
    alive=0
    for p in "$@"; do
      # A zombie (exited, not yet reaped by its parent) counts as gone.
      if kill -0 "$p" 2>/dev/null && [ "$(awk '{print $3}' "/proc/$p/stat" 2>/dev/null)" != Z ]; then alive=1; fi
    done
    [ "$alive" -eq 0 ] && return 0
    [ "$(date +%s%N)" -ge "$deadline" ] && return 1
    sleep 0.1
  done
}

# teardown ID: stop every process in the run's namespaces (controllers and
# simulators first, recorders last so they get the final samples), then
# delete the namespaces and the state directory.
teardown() {
  local tid=$1 ns pids=() rec=() p name
  for ns in $(ip netns list 2>/dev/null | awk '{print $1}' | grep -E "^rockex-$tid-" || true); do
    for p in $(ip netns pids "$ns" 2>/dev/null || true); do
      name=$(cat "/proc/$p/comm" 2>/dev/null || true)
      if [ "$name" = rockex-recorder ]; then rec+=("$p"); else pids+=("$p"); fi
    done
  done
  if [ ${#pids[@]} -gt 0 ]; then
    kill_pids TERM "${pids[@]}"
    wait_pids 6 "${pids[@]}" || { kill_pids KILL "${pids[@]}"; wait_pids 2 "${pids[@]}" || true; }
  fi
  if [ ${#rec[@]} -gt 0 ]; then
    sleep 0.3
    kill_pids TERM "${rec[@]}"
    wait_pids 6 "${rec[@]}" || { kill_pids KILL "${rec[@]}"; wait_pids 2 "${rec[@]}" || true; }
  fi
  for ns in $(ip netns list 2>/dev/null | awk '{print $1}' | grep -E "^rockex-$tid-" || true); do
    ip netns del "$ns" 2>/dev/null || log "could not delete namespace $ns"
  done
  rm -rf "${state_root:?}/$tid/pids" "$state_root/$tid/runner.pid" "$state_root/$tid/nodes" "$state_root/$tid/config" \
    "$state_root/$tid/pki"
  rmdir "$state_root/$tid" 2>/dev/null || true   # kept when it holds the default out dir
}

# cleanup [ID]: ID, or every run whose runner is gone (a live run is left alone).
cmd_cleanup() {
  local ids tid runner d
  if [ $# -gt 0 ]; then
    ids=$1
  else
    ids=$( { ip netns list 2>/dev/null | awk '{print $1}' | sed -n 's/^rockex-\([A-Za-z0-9]*\)-.*/\1/p'
             for d in "$state_root"/*/runner.pid; do [ ! -e "$d" ] || basename "$(dirname "$d")"; done; } | sort -u)
  fi
  for tid in $ids; do
    runner=$(cat "$state_root/$tid/runner.pid" 2>/dev/null || true)
    if [ $# -eq 0 ] && [ -n "$runner" ] && kill -0 "$runner" 2>/dev/null; then
      log "run $tid is live (runner $runner): left alone"
      continue
    fi
    id=$tid teardown "$tid"
    echo "cleaned up $tid"
  done
}

# --- topology -----------------------------------------------------------------

# add_node NODE INDEX: namespace, loopback, veth rx0 (10.77.0.INDEX) into the bridge.
add_node() {
  local node=$1 idx=$2 ns br
  ns=$(ns_name "$id" "$node")
  br=$(ns_name "$id" br)
  ip netns add "$ns"
  ip -n "$ns" link set lo up
  ip -n "$br" link add "v-$node" type veth peer name rx0 netns "$ns"
  ip -n "$br" link set "v-$node" master br0 up
  ip -n "$ns" addr add "$subnet.$idx/24" dev rx0
  ip -n "$ns" link set rx0 multicast on up
  # Cyclone pins rx0 and sends its multicast there; the route makes the
  # group reachable for anything that relies on the routing table.
  ip -n "$ns" route add 224.0.0.0/4 dev rx0
  node_addr[$node]="$subnet.$idx"
  echo "$node $subnet.$idx" >>"$state/nodes"
}

make_topology() {
  local br
  br=$(ns_name "$id" br)
  ip netns add "$br"
  ip -n "$br" link set lo up
  # No IGMP snooping: with no querier on this bridge it would only get in the way.
  ip -n "$br" link add br0 type bridge mcast_snooping 0
  ip -n "$br" link set br0 up
  add_node compute 1
  local r
  for ((r = 2; r <= replicas; r++)); do add_node "compute$r" "$r"; done
  local k=0 rig
  for rig in $rigs; do
    k=$((k + 1))
    add_node "$rig" $((10 + k))
  done
  k=0
  local extra
  for extra in $extra_nodes; do
    k=$((k + 1))
    add_node "$extra" $((20 + k))
  done
}

# --- services -------------------------------------------------------------------

# node_cmd NODE CMD...: NODE_CMD becomes CMD run in NODE with the DDS
# environment of this run. Run as "${NODE_CMD[@]}" & so that $! is the
# service's own pid (ip and env exec into it; a backgrounded function would
# be a subshell around it).
node_cmd() {
  local node=$1; shift
  local peers=(ROCKEX_PEER_COMPUTE="${node_addr[compute]}")
  [ -z "${node_addr[compute2]:-}" ] || peers+=(ROCKEX_PEER_COMPUTE2="${node_addr[compute2]}")
  local k=0 rig
  for rig in $rigs; do
    k=$((k + 1))
    case $k in 1) peers+=(ROCKEX_PEER_RIG1="${node_addr[$rig]}") ;; 2) peers+=(ROCKEX_PEER_RIG2="${node_addr[$rig]}") ;;
               3) peers+=(ROCKEX_PEER_EXTRA="${node_addr[$rig]}") ;; esac
  done
  [ -z "${security:-}" ] || peers+=(ROCKEX_SECURITY="$security")
  NODE_CMD=(ip netns exec "$(ns_name "$id" "$node")" env ROCKEX_DOMAIN="$domain" ROCKEX_DDS_INTERFACE=rx0
            CYCLONEDDS_URI="file://$repo/deploy/docker/cyclonedds-$dds.xml" "${peers[@]}" "$@")
}
# in_node NODE CMD...: run it in the foreground.
in_node() {
  node_cmd "$@"
  "${NODE_CMD[@]}"
}

# start NODE SERVICE CMD...: in the background, log to OUT/NODE/logs/SERVICE.log.
start() {
  local node=$1 service=$2; shift 2
  local logf="$out/$node/logs/$service.log"
  mkdir -p "$out/$node/logs"
  node_cmd "$node" "$@"
  "${NODE_CMD[@]}" >"$logf" 2>&1 &
  echo $! >"$state/pids/$node.$service"
}

# wait_log NODE SERVICE PATTERN SECONDS: until the log has PATTERN; dies if the service exited.
wait_log() {
  local node=$1 service=$2 pattern=$3 secs=$4
  local logf="$out/$node/logs/$service.log" pid
  pid=$(cat "$state/pids/$node.$service")
  local deadline=$(( $(date +%s) + secs ))
  until grep -q -- "$pattern" "$logf" 2>/dev/null; do
    kill -0 "$pid" 2>/dev/null || { tail -5 "$logf" >&2; die "$node/$service exited at start (log $logf)"; }
    [ "$(date +%s)" -lt "$deadline" ] || die "$node/$service: no '$pattern' within ${secs}s (log $logf)"
    sleep 0.1
  done
}

train_model() {
  local dir="$out/compute/train"
  mkdir -p "$dir"
  log "training a quick model in the compute node (collect 6 episodes, small pit)"
  # As the first rig (its identities are in the run's PKI; no rig node runs yet).
  in_node compute "$bin/rockex" --rig "${rigs%% *}" collect --spawn-rig --sim-small --episodes 6 --steps 20 --out "$dir/rec" \
    >"$dir/collect.log" 2>&1 || { tail -5 "$dir/collect.log" >&2; die "collect failed ($dir/collect.log)"; }
  in_node compute "$bin/rockex" dataset --in "$dir/rec" --out "$dir/train.csv" --min-rows 50 \
    >"$dir/dataset.log" 2>&1 || die "dataset failed ($dir/dataset.log)"
  in_node compute "$bin/rockex" train --data "$dir/train.csv" --out "$dir/model.pb" --restarts 1 \
    >"$dir/train.log" 2>&1 || die "train failed ($dir/train.log)"
  model="$dir/model.pb"
}

# One replica per compute node; server id = node name.
start_compute() {
  local r node
  for ((r = 1; r <= replicas; r++)); do
    node=compute; [ "$r" -eq 1 ] || node=compute$r
    start "$node" model_server "$bin/rockex-model_server" --model "$model" --server-id "$node" --log-level info
  done
  for ((r = 1; r <= replicas; r++)); do
    node=compute; [ "$r" -eq 1 ] || node=compute$r
    wait_log "$node" model_server "serving Predict" 30
  done
}

# The services rockex campaign's RigStack spawns, with the same arguments,
# except that the model server is the compute node's.
start_rig() {
  local rig=$1 body=$2
  local calib="$out/$rig/calibration.txt"
  mkdir -p "$out/$rig/logs"
  printf '# mocap-to-world calibration shared by rig_sim and mocap_bridge\npreset = motive_y_up\n' >"$calib"
  local common=(--rig "$rig" --log-level info)
  if [ "$record" -eq 1 ]; then
    start "$rig" recorder "$bin/rockex-recorder" "${common[@]}" --out "$out/$rig/recordings"
    wait_log "$rig" recorder "recording" 30
  fi
  if [ "$monitor" -eq 1 ]; then
    # What this rig's estimator can receive: RockPose in partition rig/<rig>,
    # and, as a control, the other rig's partition heard from this node.
    node_cmd "$rig" "$bin/rockex" --rig "$rig" --log-level warn echo RockPose --volatile
    "${NODE_CMD[@]}" >"$out/$rig/RockPose.jsonl" 2>"$out/$rig/logs/monitor.log" &
    echo $! >"$state/pids/$rig.monitor"
    local other
    other=$(next_rig "$rig")
    if [ "$other" != "$rig" ]; then
      node_cmd "$rig" "$bin/rockex" --rig "$other" --log-level warn echo RockPose --volatile --count 20
      "${NODE_CMD[@]}" >"$out/$rig/RockPose.from-$other.jsonl" 2>>"$out/$rig/logs/monitor.log" &
      echo $! >"$state/pids/$rig.monitor-$other"
    fi
  fi
  # Each node has its own loopback: every rig's NatNet can use port 1511.
  start "$rig" mocap_bridge "$bin/rockex-mocap_bridge" "${common[@]}" --port 1511 --bind-address 127.0.0.1 \
    --calibration "$calib" --body-id "$body"
  wait_log "$rig" mocap_bridge "listening" 30
  start "$rig" rig_sim "$bin/rockex-rig_sim" "${common[@]}" --natnet-dest 127.0.0.1:1511 --calibration "$calib" \
    --mocap-noise-m 0.0005 --mocap-noise-rad 0.002 --body-id "$body" --small --cache-dir "$cache_dir"
  start "$rig" arm_driver "$bin/rockex-arm_driver" "${common[@]}" --backend sim
  if [ -n "$model" ]; then
    start "$rig" estimator "$bin/rockex-estimator" "${common[@]}" --wait-for-server-s 60
  fi
  # What campaign gives the optimizer it spawns (approach just behind the
  # rock; the scripted push to the capture radius).
  start "$rig" optimizer "$bin/rockex-optimizer" "${common[@]}" --controller "$controller" \
    --approach-offset-x 0.25 --push-distance 0.22 --r-s 0.13 --max-steps "$max_steps"
  wait_log "$rig" rig_sim "started:" 60
  [ -z "$model" ] || wait_log "$rig" estimator "started" 60
}

# next_rig RIG: the rig after RIG in --rigs, cyclically.
next_rig() {
  local first="" prev="" r
  for r in $rigs; do
    [ -n "$first" ] || first=$r
    [ "$prev" = "$1" ] && { echo "$r"; return; }
    prev=$r
  done
  echo "$first"
}

# --- run ------------------------------------------------------------------------

cmd_run() {
  id="" out="" rigs="rig1 rig2" replicas=1 model="" train=0 controller=gp trials=2 max_steps=80 trial_timeout=300
  dds=multicast domain=0 record=0 monitor=0 hold=0 security=auto extra_nodes=""
  bin=${ROCKEX_BIN:-$repo/build/bin} cache_dir=/tmp/rockex-soil-cache
  while [ $# -gt 0 ]; do
    case "$1" in
      --id) id=$2; shift ;;
      --out) out=$2; shift ;;
      --rigs) rigs=$2; shift ;;
      --model) model=$2; shift ;;
      --train) train=1 ;;
      --controller) controller=$2; shift ;;
      --trials) trials=$2; shift ;;
      --max-steps) max_steps=$2; shift ;;
      --trial-timeout) trial_timeout=$2; shift ;;
      --dds) dds=$2; shift ;;
      --domain) domain=$2; shift ;;
      --record) record=1 ;;
      --monitor) monitor=1 ;;
      --bin) bin=$2; shift ;;
      --cache-dir) cache_dir=$2; shift ;;
      --hold) hold=1 ;;
      --replicas) replicas=$2; shift ;;
      --security) security=$2; shift ;;
      --insecure) security="" ;;
      --extra-nodes) extra_nodes=$2; shift ;;
      *) die "unknown option '$1' (see the header of $0)" ;;
    esac
    shift
  done
  [ "$(id -u)" -eq 0 ] || die "needs root (network namespaces)"
  ip netns list >/dev/null 2>&1 || die "'ip netns' is not available (iproute2)"
  case $dds in multicast|unicast) ;; *) die "--dds multicast|unicast" ;; esac
  [[ "$replicas" =~ ^[1-9]$ ]] || die "--replicas 1..9"
  [ "$dds" = multicast ] || [ "$replicas" -le 2 ] || die "--dds unicast has peer slots for 2 replicas"
  case $controller in gp|scripted) ;; *) die "--controller gp|scripted" ;; esac
  [ -x "$bin/rockex" ] || die "no rockex binaries in $bin (--bin)"
  [[ "$id" =~ ^[A-Za-z0-9]{0,8}$ ]] || die "--id: at most 8 letters and digits"
  local node_name
  for node_name in $rigs $extra_nodes; do
    [[ "$node_name" =~ ^[A-Za-z0-9_-]{1,12}$ ]] || die "node name '$node_name': 1-12 letters, digits, '_', '-'"
    case " compute compute2 br " in *" $node_name "*) die "node name '$node_name' is taken" ;; esac
  done
  [ -n "$id" ] || id=$(printf '%x%04x' "$$" "$RANDOM")
  id=${id:0:8}
  state="$state_root/$id"
  [ ! -e "$state/runner.pid" ] || die "run $id exists ($state); pick another --id or run cleanup $id"
  [ -n "$out" ] || out="$state/out"
  if [ -n "$model" ]; then
    [ -f "$model" ] || die "model $model not found"
    model=$(cd "$(dirname "$model")" && pwd)/$(basename "$model")
  fi
  [ "$controller" != gp ] || [ -n "$model" ] || [ "$train" -eq 1 ] || die "--controller gp needs --model or --train"
  mkdir -p "$state/pids" "$out"
  out=$(cd "$out" && pwd)
  echo $$ >"$state/runner.pid"
  if [ "$security" = auto ]; then
    security="$state/pki"
    "$bin/rockex" security init --out "$security" --rigs "$(echo $rigs | tr ' ' ',')" --domain "$domain" >/dev/null ||
      die "rockex security init failed"
    log "DDS Security: on, a new PKI for this run in $security (--insecure: off)"
  elif [ -n "$security" ]; then
    security=$(cd "$security" && pwd) || die "--security $security: no such directory"
    "$bin/rockex" --domain "$domain" security check --out "$security" >/dev/null ||
      die "--security $security: \`rockex --domain $domain security check --out $security\` reports a problem"
    log "DDS Security: on, PKI $security"
  else
    log "DDS Security: off (--insecure): any participant on the bridge may command an arm"
  fi
  printf 'rigs="%s"\ndds=%s\ndomain=%s\nsecurity="%s"\n' "$rigs" "$dds" "$domain" "$security" >"$state/config"
  # From here on, whatever happens, the namespaces and their processes go.
  trap 'rc=$?; trap - EXIT INT TERM; log "tearing down"; teardown "$id"; exit $rc' EXIT
  trap 'log "interrupted"; exit 130' INT
  trap 'log "terminated"; exit 143' TERM

  declare -gA node_addr=()
  local t0=$SECONDS
  make_topology
  log "namespaces $(ip netns list | awk '{print $1}' | grep -E "^rockex-$id-" | tr '\n' ' ')(dds $dds, out $out)"
  [ -n "$model" ] || [ "$train" -eq 0 ] || train_model
  [ -z "$model" ] || start_compute
  local k=0 rig
  for rig in $rigs; do
    k=$((k + 1))
    start_rig "$rig" "$k"
  done
  log "all services up in $((SECONDS - t0)) s"

  if [ "$hold" -eq 1 ]; then
    log "holding; in another shell: $0 exec $id <node> <command>; Ctrl-C to tear down"
    while :; do sleep 1; done
  fi

  # Every rig's campaign concurrently, each in its own node, against the
  # services above (--no-spawn).
  declare -A cpid=()
  for rig in $rigs; do
    mkdir -p "$out/$rig/campaign"
    node_cmd "$rig" "$bin/rockex" --rig "$rig" campaign --no-spawn --controller "$controller" --small \
      --trials "$trials" --trial-timeout "$trial_timeout" --out "$out/$rig/campaign"
    "${NODE_CMD[@]}" >"$out/$rig/campaign.log" 2>&1 &
    cpid[$rig]=$!
  done
  local failed=0 rc
  for rig in $rigs; do
    rc=0
    wait "${cpid[$rig]}" || rc=$?
    if [ "$rc" -ne 0 ] || [ ! -f "$out/$rig/campaign/summary.json" ]; then
      log "$rig: campaign failed (exit $rc; $out/$rig/campaign.log)"
      tail -5 "$out/$rig/campaign.log" >&2
      failed=1
    else
      log "$rig: $(grep -c '^trial ' "$out/$rig/campaign.log") trials, summary $out/$rig/campaign/summary.json"
    fi
  done
  # Model server statistics before the teardown stops it.
  [ -z "$model" ] || in_node compute "$bin/rockex" --log-level warn echo ModelStatus --count 1 --timeout 5 \
    >"$out/compute/ModelStatus.json" 2>/dev/null || true
  log "done in $((SECONDS - t0)) s"
  return "$failed"
}

# exec ID NODE CMD...: with the run's DDS environment, as its services have.
cmd_exec() {
  [ $# -ge 3 ] || die "usage: $0 exec ID NODE COMMAND..."
  id=$1
  local node=$2 n a; shift 2
  state="$state_root/$id"
  [ -f "$state/nodes" ] || die "no run $id (no $state/nodes)"
  # shellcheck disable=SC1091
  . "$state/config"
  declare -gA node_addr=()
  while read -r n a; do node_addr[$n]=$a; done <"$state/nodes"
  in_node "$node" "$@"
}

case "${1:-}" in
  run) shift; cmd_run "$@" ;;
  exec) shift; cmd_exec "$@" ;;
  cleanup) shift; [ "$(id -u)" -eq 0 ] || die "needs root"; cmd_cleanup "$@" ;;
  -h|--help|"") sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//' ;;
  *) die "unknown command '$1' (run | exec | cleanup)" ;;
esac
