#!/usr/bin/env bash
# deploy/docker for real, in containers on this machine:
#  1. the engine (deploy/docker/local-engine.sh: docker if it works, else
#     podman serving the Docker API, set up on the first run) and the runtime
#     image assembled from the binaries this build made (image.sh --prebuilt,
#     Dockerfile target `prebuilt`: no second compile);
#  2. docker-compose brings up compute, rig1 and rig2 (13 containers, the
#     unchanged compose.yaml) on a leased DDS domain, a project name of its
#     own; every container's health check passes;
#  3. a 2-trial GP campaign on each rig at once, run inside the rig's recorder
#     container (`rockex campaign --no-spawn`): every trial has a verdict and a
#     lambda estimate; each rig's optimizer logged control steps the model
#     server answered (round trips >= 1);
#  4. during those campaigns, once both rigs are in a trial with steps the
#     model server answered, SIGKILL of the model server in the compute
#     container: `restart:` brings the container back, a new server is ready
#     (a ModelStatus stamped after the kill, a second "serving" start in the
#     container's log), and each rig runs control steps the new server
#     answers (optimizer log lines after the new server's start, with round
#     trips). A rig whose campaign had no such step (its last trial ended
#     while the server was still down) runs one more trial after the
#     restart, whose steps must be answered and which must have a verdict:
#     the check never depends on a campaign still running by luck;
#  5. the recordings on both rigs' volumes are valid MCAP files (read with
#     `rockex mcap validate` in a container on the volume);
#  6. teardown (EXIT trap, so also on failure): no container, network,
#     volume or image of the run is left.
# Exit 77 (ctest: skipped) without docker-compose, or when no engine can be
# set up (not Debian, no root/sudo). Model: ROCKEX_DEPLOY_MODEL, else the one
# cached in ROCKEX_TEST_TMP/model.pb (the netns tests share it), else trained
# here on the host while the engine and the image are prepared.
set -euo pipefail
src=${ROCKEX_SOURCE:?ROCKEX_SOURCE not set}
bin=${ROCKEX_BIN:?ROCKEX_BIN not set}
dir=$src/deploy/docker
py=/usr/bin/python3
skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*" >&2; exit 1; }
ok() { echo "ok: $*"; }
t_start=$SECONDS
lap() { echo "time: $1: $((SECONDS - ${2:-t_start})) s"; }

command -v docker-compose >/dev/null 2>&1 || skip "docker-compose is not installed (deploy/setup.sh installs it)"
[ "$(id -u)" -eq 0 ] || sudo -n true 2>/dev/null || command -v docker >/dev/null 2>&1 ||
  skip "not root, no sudo and no docker: cannot set up a container engine"
cache=${ROCKEX_TEST_TMP:-/tmp/rockex-test}
mkdir -p "$cache"
tmp=$(mktemp -d "$cache/compose.XXXXXX")

# A DDS domain of our own: the lease of tests/integration/support (flock on
# /tmp/rockex-test-domain-<id>.lock, held by this shell and its children).
lease_domain() {
  local first=1 last=230 pool i id f fd
  if [ -n "${ROCKEX_TEST_DOMAINS:-}" ]; then IFS=- read -r first last <<<"$ROCKEX_TEST_DOMAINS"; fi
  pool=$((last - first + 1))
  for ((i = 0; i < pool; i++)); do
    id=$((first + ($$ + i) % pool)) f=/tmp/rockex-test-domain-$id.lock
    exec {fd}<>"$f" || continue
    chmod 0666 "$f" 2>/dev/null || true
    if flock -n "$fd"; then domain=$id; return 0; fi
    exec {fd}>&-
  done
  fail "every DDS domain id is taken"
}
lease_domain
project=rockexct$$
image=localhost/rockex-test:$project
echo "domain $domain, compose project $project, image $image"

# --- model (background: it only needs the host) ------------------------------
model=${ROCKEX_DEPLOY_MODEL:-}
[ -n "$model" ] || { [ -f "$cache/model.pb" ] && model=$cache/model.pb; } || true
train_pid=""
if [ -z "$model" ]; then
  (
    set -e
    r=(--domain "$domain" --rig "train$$" --log-level warn)
    "$bin/rockex" "${r[@]}" collect --spawn-rig --sim-small --episodes 6 --steps 20 --out "$tmp/train/rec"
    "$bin/rockex" dataset --in "$tmp/train/rec" --out "$tmp/train/train.csv" --min-rows 50
    "$bin/rockex" train --data "$tmp/train/train.csv" --out "$tmp/train/model.pb" --restarts 1
  ) >"$tmp/train.log" 2>&1 &
  train_pid=$!
fi

# --- engine --------------------------------------------------------------------
t0=$SECONDS
"$dir/local-engine.sh" setup >"$tmp/engine.env" 2>"$tmp/engine.log" ||
  { cat "$tmp/engine.log"; fail "local-engine.sh setup failed"; }
cat "$tmp/engine.log"
# shellcheck disable=SC1091
. "$tmp/engine.env"
lap "engine setup" "$t0"
cli=docker
[ "${ROCKEX_ENGINE:-docker}" != podman ] || cli=podman

compose=(docker-compose -p "$project" -f "$dir/compose.yaml")
export ROCKEX_IMAGE=$image ROCKEX_DOMAIN=$domain ROCKEX_MODELS_DIR=$tmp/models ROCKEX_MODEL=model.pb
export ROCKEX_SIM_ARGS=--small COMPOSE_PROFILES=compute,rig1,rig2 ROCKEX_LOG_LEVEL=info
export COMPOSE_HTTP_TIMEOUT=120

# Whatever happens, nothing of the run is left: containers, network, volumes, image.
watchdog=""
teardown() {
  local rc=$?
  set +e
  [ -z "$watchdog" ] || kill $(pgrep -P "$watchdog") "$watchdog" 2>/dev/null
  [ -z "$train_pid" ] || kill "$train_pid" 2>/dev/null
  if [ "$rc" -ne 0 ]; then
    echo "--- container states and the last log lines (failure)"
    "${compose[@]}" ps 2>&1 | tail -20
    "${compose[@]}" logs --no-color >"$cache/compose-$project.log" 2>&1
    cp "$tmp"/*.log "$cache/" 2>/dev/null
    tail -60 "$cache/compose-$project.log"
    echo "(every container's log: $cache/compose-$project.log)"
  fi
  local t0=$SECONDS vols
  # Every volume of the run, the anonymous ones (the image's VOLUMEs) too.
  vols=$("$py" - "$project" <<'EOF'
import docker, sys
c = docker.from_env(timeout=60)
print(" ".join(sorted({m["Name"] for x in c.containers.list(all=True, filters={"label": f"com.docker.compose.project={sys.argv[1]}"})
                       for m in x.attrs.get("Mounts", []) if m.get("Type") == "volume"})))
EOF
  )
  # rig_sim runs in its bridge's network namespace; podman removes a container
  # only after those that share its namespace, so they go first.
  "${compose[@]}" rm -f -s -v rig1-rig_sim rig2-rig_sim >"$tmp/down.log" 2>&1
  "${compose[@]}" down -v --remove-orphans -t 10 >>"$tmp/down.log" 2>&1
  "$cli" rmi -f "$image" >/dev/null 2>&1
  local left
  left=$("$py" - "$project" $vols <<'EOF'
import docker, sys
p, vols = sys.argv[1], set(sys.argv[2:])
c = docker.from_env(timeout=60)
left = [f"container {x.name}" for x in c.containers.list(all=True, filters={"label": f"com.docker.compose.project={p}"})]
left += [f"network {n.name}" for n in c.networks.list() if n.name.startswith(p + "_")]
left += [f"volume {v.name}" for v in c.volumes.list() if v.name.startswith(p + "_") or v.name in vols]
print(" ".join(left))
EOF
  )
  echo "time: teardown: $((SECONDS - t0)) s"
  if [ -n "$left" ]; then
    echo "FAIL: left after teardown: $left" >&2
    rc=1
  elif [ "$rc" -eq 0 ]; then
    echo "ok: torn down: no container, network or volume of $project left"
  fi
  rm -rf "$tmp"
  exit "$rc"
}
trap teardown EXIT
# ctest kills a test at its timeout without running traps: stop ourselves
# first (ROCKEX_COMPOSE_DEADLINE_S, default 500 s from the start), so the
# teardown still runs within ctest's 600 s.
trap 'echo "FAIL: deadline reached (${deadline_s} s), tearing down" >&2; exit 1' TERM INT
deadline_s=${ROCKEX_COMPOSE_DEADLINE_S:-500}
# (Its output away from ctest's pipe, or ctest waits for its sleep.)
( sleep $((deadline_s - SECONDS)) && kill -TERM $$ ) >/dev/null 2>&1 &
watchdog=$!

# --- image ---------------------------------------------------------------------
t0=$SECONDS
"$dir/image.sh" --prebuilt "$bin" --tag "$image" 2>&1 | tail -3
lap "image assembly" "$t0"

# --- model ready ----------------------------------------------------------------
mkdir -p "$tmp/models"
if [ -n "$train_pid" ]; then
  t0=$SECONDS
  wait "$train_pid" || { tail -20 "$tmp/train.log"; train_pid=""; fail "training the model failed"; }
  train_pid=""
  cp "$tmp/train/model.pb" "$cache/model.pb.$$" && mv "$cache/model.pb.$$" "$cache/model.pb"  # for the next run
  model=$cache/model.pb
  echo "time: model trained (waited $((SECONDS - t0)) s after the image)"
fi
cp "$model" "$tmp/models/model.pb"
# The containers run as user rockex: the bind-mounted directory must be readable.
chmod 0755 "$tmp" "$tmp/models"
chmod 0644 "$tmp/models/model.pb"

# --- up, health ------------------------------------------------------------------
t0=$SECONDS
if ! "${compose[@]}" up -d --no-build >"$tmp/up.log" 2>&1; then
  # A podman API service left running from an earlier session can refuse to
  # start any container ("Cannot start service ...: exit status 1" or "write
  # child: broken pipe") while a fresh one starts them all: restart the
  # engine once (the fix an operator would make, said here) and try again.
  # A second refusal fails the test.
  grep -q "Cannot start service" "$tmp/up.log" || { cat "$tmp/up.log"; fail "docker-compose up failed"; }
  echo "engine: containers refused to start; restarting the local engine once:"
  grep "Cannot start service" "$tmp/up.log" | head -3
  "${compose[@]}" down -v --remove-orphans -t 5 >>"$tmp/down-before-retry.log" 2>&1 || true
  "$dir/local-engine.sh" stop >>"$tmp/engine.log" 2>&1 || true
  "$dir/local-engine.sh" setup >"$tmp/engine.env" 2>>"$tmp/engine.log" ||
    { cat "$tmp/engine.log"; fail "local-engine.sh setup failed on the restart"; }
  # shellcheck disable=SC1091
  . "$tmp/engine.env"
  "${compose[@]}" up -d --no-build >"$tmp/up.log" 2>&1 ||
    { cat "$tmp/up.log"; fail "docker-compose up failed (also after restarting the engine)"; }
fi
lap "docker-compose up -d" "$t0"
"$py" - "$project" 180 <<'EOF' || fail "not every container became healthy"
import docker, sys, time
project, limit = sys.argv[1], float(sys.argv[2])
c = docker.from_env(timeout=60)
t0 = time.time()
want = 13
while True:
    cs = c.containers.list(all=True, filters={"label": f"com.docker.compose.project={project}"})
    state = {}
    for x in cs:
        st = x.attrs["State"]
        health = (st.get("Health") or {}).get("Status", "none")
        state[x.name] = (st.get("Status"), health)
    healthy = [n for n, (s, h) in state.items() if s == "running" and h == "healthy"]
    if len(cs) == want and len(healthy) == want:
        print(f"ok: all {want} containers healthy after {time.time() - t0:.0f} s")
        break
    # Not earlier on "unhealthy" or "exited": a check that failed can pass
    # again and `restart:` restarts what exited, as on a real host.
    if time.time() - t0 > limit:
        print(f"FAIL: {len(healthy)}/{want} healthy after {time.time() - t0:.0f} s; "
              f"not healthy: {sorted((n, v) for n, v in state.items() if n not in healthy)}", file=sys.stderr)
        sys.exit(1)
    time.sleep(1)
EOF
lap "up to all healthy" "$t0"

# --- campaigns through the containers ----------------------------------------------
# campaign RIG TRIALS OUT: `rockex campaign` in RIG's recorder container
# (its volume holds the output), on the services of that rig.
campaign() {
  "${compose[@]}" exec -T "$1-recorder" rockex campaign --no-spawn --small --controller gp \
    --trials "$2" --seed "$4" --trial-timeout 120 --out "/recordings/$3"
}
# fetch RIG NAME: the campaign's trials.csv and summary.json, out of the container.
fetch() {
  mkdir -p "$tmp/$1/$2"
  local f
  for f in trials.csv summary.json; do
    "${compose[@]}" exec -T "$1-recorder" cat "/recordings/$2/$f" >"$tmp/$1/$2/$f" ||
      fail "$1: /recordings/$2/$f not readable"
  done
}
# The logs of the optimizers and of the model server, read through the engine
# API (one process per question: docker-compose logs takes seconds each).
# Timestamps are the services' own (spdlog, the same clock and zone in every
# container of the image), so lines of different containers compare.
#   logq.py episode RIG               the last EpisodeEvent BEGIN episode the optimizer saw (-1: none)
#   logq.py in-trial BASE1 BASE2 LIMIT PID...
#                                     wait (LIMIT s) until both rigs' optimizers are in an
#                                     episode after BASE1/BASE2 (a campaign's trial), each with
#                                     a step the model server answered and not ended; fails
#                                     when the PIDs (the campaigns) are all gone first
#   logq.py serving                   how many times the model server started serving, and when last
#   logq.py answered RIG SINCE        the optimizer's steps a model server answered after SINCE
cat >"$tmp/logq.py" <<'EOF'
import docker, os, re, sys, time
project = os.environ["ROCKEX_COMPOSE_PROJECT"]
c = docker.from_env(timeout=60)
line_re = re.compile(r"^\[(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d+)\] (.*)$")
def lines(service):
    x = c.containers.list(all=True, filters={"label": [f"com.docker.compose.project={project}",
                                                       f"com.docker.compose.service={service}"]})
    if not x: return []
    out = []
    for raw in x[0].logs(stdout=True, stderr=True).decode("utf-8", "replace").splitlines():
        m = line_re.match(raw)
        if m: out.append((m.group(1), m.group(2)))
    return out
begin_re = re.compile(r"EpisodeEvent BEGIN episode (\d+)")
step_re = re.compile(r"\] episode (\d+) step \d+ \w+: .* round trips ([1-9]\d*):")
ended_re = re.compile(r"\] episode (\d+) ended in ")
def last_episode(rig):
    eps = [int(m.group(1)) for _, t in lines(f"{rig}-optimizer") if (m := begin_re.search(t))]
    return max(eps, default=-1)
def trial_state(rig, base):
    """(episode, answered steps in it) when the optimizer is in an episode after base that has not ended."""
    ep, answered, ended = None, 0, False
    for _, t in lines(f"{rig}-optimizer"):
        if (m := begin_re.search(t)) and int(m.group(1)) > base:
            if int(m.group(1)) != ep: ep, answered, ended = int(m.group(1)), 0, False
        elif ep is not None and (m := step_re.search(t)) and int(m.group(1)) == ep:
            answered += 1
        elif ep is not None and (m := ended_re.search(t)) and int(m.group(1)) == ep:
            ended = True
    return (ep, answered) if ep is not None and not ended else (None, 0)
def running(pid):  # not gone, and not a zombie its parent (the test's shell) has yet to wait for
    try: return open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError: return False
cmd = sys.argv[1]
if cmd == "episode":
    print(last_episode(sys.argv[2]))
elif cmd == "in-trial":
    bases, limit, pids = (int(sys.argv[2]), int(sys.argv[3])), float(sys.argv[4]), [int(p) for p in sys.argv[5:]]
    t0 = time.time()
    while True:
        states = [trial_state(r, b) for r, b in zip(("rig1", "rig2"), bases)]
        if all(ep is not None and n > 0 for ep, n in states):
            print(" ".join(f"{r} in episode {ep} with {n} answered steps" for r, (ep, n) in zip(("rig1", "rig2"), states)))
            sys.exit(0)
        alive = [p for p in pids if running(p)]
        if not alive or time.time() - t0 > limit:
            print(f"rigs not both in a trial with answered steps ({'campaigns ended' if not alive else f'{limit:.0f} s'}): "
                  f"{dict(zip(('rig1', 'rig2'), states))}", file=sys.stderr)
            sys.exit(1)
        time.sleep(0.5)
elif cmd == "serving":
    starts = [ts for ts, t in lines("compute") if "] serving Predict as " in t]
    print(len(starts), starts[-1] if starts else "-")
elif cmd == "answered":
    rig, since = sys.argv[2], sys.argv[3]
    print(sum(1 for ts, t in lines(f"{rig}-optimizer") if ts > since and step_re.search(t)))
EOF
logq() { ROCKEX_COMPOSE_PROJECT=$project "$py" "$tmp/logq.py" "$@"; }
check_trials() {  # check_trials NAME TRIALS RIG...
  "$py" - "$tmp" "$@" <<'EOF'
import csv, json, math, os, sys
tmp, name, want, rigs = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4:]
errors = []
for rig in rigs:
    d = os.path.join(tmp, rig, name)
    s = json.load(open(os.path.join(d, "summary.json")))
    rows = list(csv.DictReader(open(os.path.join(d, "trials.csv"))))
    if s.get("trials") != want or len(rows) != want:
        errors.append(f"{rig}/{name}: {len(rows)} trials (summary {s.get('trials')}), want {want}")
    for r in rows:
        if r["success"] not in ("0", "1") or not r["reason"]:
            errors.append(f"{rig}/{name}: trial {r['trial']} has no verdict: {r}")
        if not r["length_estimate_m"] or not math.isfinite(float(r["length_estimate_m"])):
            errors.append(f"{rig}/{name}: trial {r['trial']} has no lambda estimate (no estimator answers)")
    print(f"ok: {rig}/{name}: {len(rows)} trials with verdicts: " + ", ".join(
        f"{r['rock_id']} {r['final_stage']} success={r['success']} steps={r['steps']} "
        f"lambda={float(r['length_estimate_m']):.3f}" for r in rows if r["length_estimate_m"]))
if errors:
    print("\n".join("FAIL: " + e for e in errors), file=sys.stderr)
    sys.exit(1)
EOF
}

# The compute server's ModelStatus, seen from rig1's recorder container.
status_json() {
  "${compose[@]}" exec -T rig1-recorder rockex --log-level error echo ModelStatus --count 1 --timeout 5 2>/dev/null |
    grep -F '"server_id":"compute"' | head -n 1
}
json_field() { sed -n "s/.*\"$1\":\([0-9]*\).*/\1/p" <<<"$2"; }

# The campaigns run while the model server is killed: once both rigs are in
# a trial of their campaign with steps the server answered, SIGKILL it.
# `restart:` must bring the container back, a new server must be ready, and
# each rig must then run control steps the new server answers. A rig whose
# campaign had no such step after the restart (its trials all ended while
# the server was down: a slow restart) runs one more trial, which must.
# ROCKEX_COMPOSE_KILL_LATE=1 kills only after the campaigns ended, to run
# that path. (Whether the steps were answered at all before the kill: the
# in-trial wait, and every trial's lambda estimate.)
e1=$(logq episode rig1) && e2=$(logq episode rig2) || fail "the optimizers' logs are not readable"
tc=$SECONDS
campaign rig1 2 campaign 11 >"$tmp/rig1.campaign.log" 2>&1 & p1=$!
campaign rig2 2 campaign 12 >"$tmp/rig2.campaign.log" 2>&1 & p2=$!
wait_campaigns() {
  local rc1=0 rc2=0
  wait "$p1" || rc1=$?
  wait "$p2" || rc2=$?
  for r in rig1 rig2; do tail -4 "$tmp/$r.campaign.log" | sed "s/^/$r: /"; done
  [ "$rc1" -eq 0 ] || { cat "$tmp/rig1.campaign.log"; fail "rig1 campaign exited $rc1"; }
  [ "$rc2" -eq 0 ] || { cat "$tmp/rig2.campaign.log"; fail "rig2 campaign exited $rc2"; }
}
if [ "${ROCKEX_COMPOSE_KILL_LATE:-0}" = 1 ]; then
  wait_campaigns
  ok "campaigns ended before the kill (ROCKEX_COMPOSE_KILL_LATE)"
else
  # The moment only: were the rigs never both in a trial at once, the kill
  # comes after the campaigns and each rig runs one more trial (below).
  if where=$(logq in-trial "$e1" "$e2" 240 "$p1" "$p2"); then ok "$where, $((SECONDS - tc)) s into the campaigns"
  else
    for r in rig1 rig2; do
      [ "$(logq answered "$r" "")" -gt 0 ] || fail "$r: no control step the model server answered before the kill"
    done
    echo "note: the rigs were not both in a trial with answered steps at once; the kill comes now"
  fi
fi
read -r starts0 _ < <(logq serving) || fail "no model server log from compute"
read -r cid pid restarts < <("$py" - "$project" <<'EOF'
import docker, sys
c = docker.from_env(timeout=60)
x = c.containers.list(filters={"label": [f"com.docker.compose.project={sys.argv[1]}", "com.docker.compose.service=compute"]})[0]
print(x.id, x.attrs["State"]["Pid"], x.attrs.get("RestartCount", 0))
EOF
)
# init: true makes the server a child of the container's init; kill it, not
# the init, as a crash would (`docker kill` counts as a manual stop).
server_pid=$(pgrep -P "$pid" -f rockex-model_server | head -n 1 || true)
[ -n "$server_pid" ] || server_pid=$pid
t0=$SECONDS
kill_ns=$(date +%s%N)
kill -KILL "$server_pid"
"$py" - "$cid" "$restarts" 60 <<'EOF' || fail "the compute container did not come back"
import docker, sys, time
c = docker.from_env(timeout=60)
cid, before, limit = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
t0 = time.time()
seen_down = False
while time.time() - t0 < limit:
    x = c.containers.get(cid)
    st = x.attrs["State"]
    n = x.attrs.get("RestartCount", 0)
    if st["Status"] != "running": seen_down = True
    if st["Status"] == "running" and (n > before or seen_down):
        print(f"ok: compute restarted by its policy {x.attrs['HostConfig']['RestartPolicy']['Name']} "
              f"(restart count {before} -> {n}) {time.time() - t0:.1f} s after the kill")
        sys.exit(0)
    time.sleep(0.2)
print(f"FAIL: compute not running again {limit:.0f} s after the kill: {st['Status']}", file=sys.stderr)
sys.exit(1)
EOF
# Ready: a ModelStatus of the new server (stamped after the kill) says so.
deadline=$((SECONDS + 60)) after=""
stamp=0
until grep -q '"ready":true' <<<"$after" && [ "$stamp" -gt "$kill_ns" ]; do
  [ $SECONDS -lt $deadline ] || fail "compute's model server not ready within 60 s of the kill (last status: ${after:-none})"
  after=$(status_json || true)
  stamp=$(json_field stamp_ns "$after") stamp=${stamp:-0}
done
read -r starts since < <(logq serving)
[ "$starts" -gt "$starts0" ] || fail "the model server did not start serving again (started $starts0 -> $starts times)"
ok "compute's model server ready again $((SECONDS - t0)) s after the kill (serving since $since, requests_served $(json_field requests_served "$after"))"
[ "${ROCKEX_COMPOSE_KILL_LATE:-0}" = 1 ] || wait_campaigns
lap "two 2-trial campaigns at once, the model server killed and restarted during them" "$tc"
fetch rig1 campaign
fetch rig2 campaign
check_trials campaign 2 rig1 rig2
# Each rig's control steps after the restart, answered by the new server.
again=()
for r in rig1 rig2; do
  n=$(logq answered "$r" "$since")
  if [ "$n" -gt 0 ]; then ok "$r: $n control steps answered by the restarted model server during its campaign"
  else again+=("$r"); echo "$r: its campaign had no step after the restart; one more trial"; fi
done
if [ ${#again[@]} -gt 0 ]; then
  t1=$SECONDS pids=()
  for r in "${again[@]}"; do
    campaign "$r" 1 after 13 >"$tmp/$r.after.log" 2>&1 & pids+=($!)
  done
  for i in "${!again[@]}"; do
    wait "${pids[$i]}" || { cat "$tmp/${again[$i]}.after.log"; fail "${again[$i]}: the trial after the restart exited non-zero"; }
    fetch "${again[$i]}" after
  done
  check_trials after 1 "${again[@]}"
  for r in "${again[@]}"; do
    n=$(logq answered "$r" "$since")
    [ "$n" -gt 0 ] || fail "$r: no control step answered after the restart (its trial after the restart ran without the model server)"
    ok "$r: $n control steps of its trial after the restart answered by the restarted model server"
  done
  lap "one trial after the restart on ${again[*]}" "$t1"
fi

# --- recordings on the volumes -------------------------------------------------------
# Stop the recorders first so they close their last file.
"${compose[@]}" stop -t 10 rig1-recorder rig2-recorder >/dev/null 2>&1
for r in rig1 rig2; do
  out=$("${compose[@]}" run --rm --no-deps -T "$r-recorder" sh -c \
    'n=0; for f in $(find /recordings -maxdepth 1 -name "*.mcap"); do rockex mcap validate "$f" >/dev/null || { echo "invalid $f"; exit 1; }; n=$((n+1)); done; echo "$n valid"; ls /recordings/campaign' 2>&1) ||
    { echo "$out"; fail "$r: recordings on the volume not readable"; }
  n=$(sed -n 's/^\([0-9]*\) valid$/\1/p' <<<"$out")
  [ "${n:-0}" -ge 2 ] || { echo "$out"; fail "$r: $n valid MCAP recordings on the volume, want one per trial (2)"; }
  grep -qx trials.csv <<<"$out" || { echo "$out"; fail "$r: the campaign's output is not on the volume"; }
  ok "$r: $n MCAP recordings on volume ${project}_$r-recordings, all valid; the campaign output beside them"
done
lap "total (teardown follows)"
