# Shared by the netns fault/failover tests (sourced, not run): a held
# deploy/netns run (`rockex-netns.sh run --hold`) that the test drives from
# outside with `exec`, SIGKILLs and restarts of its services, monitors, and a
# teardown that runs on every exit path.
#   netns_prereqs                  skip (77) unless root with a working `ip netns`
#   netns_model                    MODEL_ARGS (--model M, or --train)
#   netns_run_id PREFIX            a fresh 8-character run id starting with PREFIX
#   hold_start ID OUT ARGS...      start the runner with --hold, wait for "all services up";
#                                  a model it trained (no model yet) is cached for later tests
#   hold_stop                      SIGTERM the runner, wait, assert nothing of the run is left
#   nexec NODE CMD...              run CMD in NODE (foreground)
#   nbg NAME NODE CMD...           run CMD in NODE in the background (stdout OUT/NAME.out), remembered
#   svc_pid NODE SERVICE           pid of a service from the runner's pid files (or a restart of ours)
#   kill9 NODE SERVICE             SIGKILL it; KILL_T = wall time of the kill (s since epoch)
#   restart NODE SERVICE           start it again with its original command line (saved by kill9);
#                                  RESTART_T = when its process appeared (call without a subshell)
#   now_s                          wall time, s since epoch (ms resolution)
src=${ROCKEX_SOURCE:?ROCKEX_SOURCE not set}
bin=${ROCKEX_BIN:?ROCKEX_BIN not set}
runner=$src/deploy/netns/rockex-netns.sh
state_root=${ROCKEX_NETNS_STATE:-/tmp/rockex-netns}
py=/usr/bin/python3
skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*" >&2; exit 1; }
ok() { echo "ok: $*"; }
now_s() { date +%s.%N | cut -c1-14; }

netns_prereqs() {
  [ "$(id -u)" -eq 0 ] || skip "not root (network namespaces need it)"
  command -v ip >/dev/null 2>&1 || skip "no ip (iproute2)"
  local probe=rockex-probe$$
  ip netns add "$probe" 2>/dev/null || skip "'ip netns add' does not work here"
  ip netns del "$probe"
  cache=${ROCKEX_TEST_TMP:-/tmp/rockex-test}
  mkdir -p "$cache"
}

netns_model() {
  model=${ROCKEX_DEPLOY_MODEL:-}
  [ -n "$model" ] || { [ -f "$cache/model.pb" ] && model=$cache/model.pb; } || true
  MODEL_ARGS=(--train)
  [ -z "$model" ] || MODEL_ARGS=(--model "$model")
}

netns_run_id() { local i; i=$(printf '%s%x%03x' "$1" "$$" $((RANDOM % 4096))); echo "${i:0:8}"; }

hold_id="" hold_pid="" hold_out="" bg_pids=()
declare -A saved_cmd=() saved_env=() restarted_pid=()

# Whatever happens, no process or namespace of ours outlives the test.
netns_teardown() {
  local p
  for p in "${bg_pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  if [ -n "$hold_pid" ] && kill -0 "$hold_pid" 2>/dev/null; then
    kill -TERM "$hold_pid" 2>/dev/null || true
    for _ in $(seq 1 150); do kill -0 "$hold_pid" 2>/dev/null || break; sleep 0.1; done
  fi
  [ -z "$hold_id" ] || "$runner" cleanup "$hold_id" >/dev/null 2>&1 || true
}
trap netns_teardown EXIT

hold_start() {
  hold_id=$1 hold_out=$2; shift 2
  mkdir -p "$hold_out"
  "$runner" run --id "$hold_id" --out "$hold_out" --bin "$bin" --hold "$@" >"$hold_out/runner.log" 2>&1 &
  hold_pid=$!
  local deadline=$((SECONDS + 240))
  until grep -q "all services up" "$hold_out/runner.log" 2>/dev/null; do
    kill -0 "$hold_pid" 2>/dev/null || { cat "$hold_out/runner.log"; fail "runner exited before the services were up"; }
    [ $SECONDS -lt $deadline ] || { cat "$hold_out/runner.log"; fail "services not up within 240 s"; }
    sleep 0.2
  done
  grep "all services up" "$hold_out/runner.log"
  [ -n "$model" ] || { cp "$hold_out/compute/train/model.pb" "$cache/model.pb"; model=$cache/model.pb; }
}

hold_stop() {
  local p
  for p in "${bg_pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  kill -TERM "$hold_pid" 2>/dev/null || true
  local rc=0
  wait "$hold_pid" || rc=$?
  hold_pid=""
  [ "$rc" -eq 143 ] || { tail -5 "$hold_out/runner.log"; fail "runner exited $rc on SIGTERM (want 143)"; }
  local left
  left=$(ip netns list | awk '{print $1}' | grep -E "^rockex-$hold_id-" || true)
  [ -z "$left" ] || fail "namespaces left after the run: $left"
  ok "run $hold_id torn down: no namespace left"
}

nexec() { "$runner" exec "$hold_id" "$@"; }
nbg() {
  local name=$1; shift
  "$runner" exec "$hold_id" "$@" >"$hold_out/$name.out" 2>"$hold_out/$name.err" &
  bg_pids+=($!)
}

svc_pid() {
  local key="$1.$2"
  if [ -n "${restarted_pid[$key]:-}" ]; then echo "${restarted_pid[$key]}"; return; fi
  cat "$state_root/$hold_id/pids/$key"
}

kill9() {
  local node=$1 service=$2 pid
  pid=$(svc_pid "$node" "$service")
  [ -r "/proc/$pid/cmdline" ] || fail "$node/$service (pid $pid) is not running"
  saved_cmd["$node.$service"]=$(tr '\0' '\n' <"/proc/$pid/cmdline")
  kill -KILL "$pid"
  KILL_T=$(now_s)
  local i
  for i in $(seq 1 50); do [ -e "/proc/$pid" ] && [ "$(awk '{print $3}' "/proc/$pid/stat" 2>/dev/null)" != Z ] || break; sleep 0.05; done
}

# restart NODE SERVICE: same argv (the runner's exec gives it the same DDS
# environment), log appended to the service's log; its pid is the process of
# that binary in NODE's namespace that is not the killed one.
restart() {
  local node=$1 service=$2 key="$1.$2" argv=() p
  mapfile -t argv <<<"${saved_cmd[$key]}"
  "$runner" exec "$hold_id" "$node" "${argv[@]}" >>"$hold_out/$node/logs/$service.log" 2>&1 &
  local ns="rockex-$hold_id-$node" comm
  comm=$(basename "${argv[0]}" | cut -c1-15)
  for _ in $(seq 1 100); do
    for p in $(ip netns pids "$ns" 2>/dev/null); do
      [ "$(cat "/proc/$p/comm" 2>/dev/null)" = "$comm" ] && { restarted_pid[$key]=$p; RESTART_T=$(now_s); return; }
    done
    sleep 0.05
  done
  fail "restart of $node/$service: no $comm process appeared"
}
