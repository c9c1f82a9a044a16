#!/usr/bin/env bash
# The deployment topology for real, on network namespaces (deploy/netns):
#  1. one model server in node `compute` serves two simulated rigs in nodes
#     `rig1` and `rig2` that run capture campaigns concurrently (GP
#     controller, 2 trials each); both finish with a verdict per trial, both
#     estimators made model round trips, and the server counted them;
#  2. partition isolation: every RockPose in rig1's partition is rig1's rock
#     (NatNet body 1; rig2's is body 2), and the reverse, while the control
#     monitors show each rig's traffic does reach the other's node;
#  3. unicast discovery (cyclonedds-unicast.xml, no multicast) between
#     compute and a rig; the containers' health probe passes for each live
#     service and fails for a rig that is not there; then Ctrl-C (SIGINT)
#     tears the run down: no namespace, no process left;
#  4. `cleanup` removes a stale run's namespaces and the processes in them.
# Needs root and `ip netns`; exit 77 (ctest: skipped) otherwise.
# Model: ROCKEX_DEPLOY_MODEL, else ROCKEX_TEST_TMP/model.pb from an earlier
# run, else the runner trains one (about a minute more).
set -euo pipefail
src=${ROCKEX_SOURCE:?ROCKEX_SOURCE not set}
bin=${ROCKEX_BIN:?ROCKEX_BIN not set}
runner=$src/deploy/netns/rockex-netns.sh
py=/usr/bin/python3
skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*" >&2; exit 1; }
ok() { echo "ok: $*"; }

[ "$(id -u)" -eq 0 ] || skip "not root (network namespaces need it)"
command -v ip >/dev/null 2>&1 || skip "no ip (iproute2)"
probe=rockex-probe$$
ip netns add "$probe" 2>/dev/null || skip "'ip netns add' does not work here"
ip netns del "$probe"

cache=${ROCKEX_TEST_TMP:-/tmp/rockex-test}
mkdir -p "$cache"
tmp=$(mktemp -d "$cache/netns.XXXXXX")
ids=() id1="" id2="" id3=""
# Whatever happens here, no run of ours outlives the test.
trap 'for i in "${ids[@]}"; do "$runner" cleanup "$i" >/dev/null 2>&1 || true; done' EXIT
# new_id VAR: a fresh run id in VAR, remembered for the EXIT trap (no subshell).
new_id() { local i; i=$(printf 't%x%03x' "$$" $((RANDOM % 4096))); i=${i:0:8}; ids+=("$i"); printf -v "$1" %s "$i"; }
left_behind() {  # left_behind ID: namespaces or processes of run ID still there
  ip netns list | awk '{print $1}' | grep -E "^rockex-$1-" || true
}

model=${ROCKEX_DEPLOY_MODEL:-}
[ -n "$model" ] || { [ -f "$cache/model.pb" ] && model=$cache/model.pb; } || true
model_args=(--train)
[ -z "$model" ] || model_args=(--model "$model")

# --- 1 and 2: two rigs, one model server, concurrent campaigns ---------------
new_id id1
t0=$SECONDS
set +e
"$runner" run --id "$id1" --out "$tmp/run" --bin "$bin" "${model_args[@]}" --controller gp \
  --trials 2 --max-steps 25 --trial-timeout 90 --monitor --cache-dir "$cache/soil" >"$tmp/run.log" 2>&1
rc=$?
set -e
cat "$tmp/run.log"
[ "$rc" -eq 0 ] || fail "runner exited $rc"
echo "two-rig run: $((SECONDS - t0)) s"
[ -n "$model" ] || cp "$tmp/run/compute/train/model.pb" "$cache/model.pb"   # for the next run
[ -z "$(left_behind "$id1")" ] || fail "namespaces left after the run: $(left_behind "$id1")"

"$py" - "$tmp/run" <<'EOF'
import csv, json, math, re, sys, os
run = sys.argv[1]
errors = []
round_trips = 0
for rig, body, other, other_body in (("rig1", 1, "rig2", 2), ("rig2", 2, "rig1", 1)):
    d = os.path.join(run, rig)
    summary = json.load(open(os.path.join(d, "campaign", "summary.json")))
    if summary.get("trials") != 2: errors.append(f"{rig}: summary trials {summary.get('trials')}, want 2")
    rows = list(csv.DictReader(open(os.path.join(d, "campaign", "trials.csv"))))
    if len(rows) != 2: errors.append(f"{rig}: {len(rows)} trials in trials.csv, want 2")
    for r in rows:
        if r["success"] not in ("0", "1") or not r["reason"]:
            errors.append(f"{rig}: trial {r['trial']} has no verdict: {r}")
        if not r["length_estimate_m"] or not math.isfinite(float(r["length_estimate_m"])):
            errors.append(f"{rig}: trial {r['trial']} has no lambda estimate (estimator silent)")
        if int(r["steps"]) < 1: errors.append(f"{rig}: trial {r['trial']} ran no control step ({r['final_stage']}: {r['reason']})")
    print(f"ok: {rig}: {len(rows)} trials with verdicts: " +
          ", ".join(f"{r['rock_id']} {r['final_stage']} success={r['success']}" for r in rows))
    est = open(os.path.join(d, "logs", "estimator.log")).read()
    m = re.search(r"stopped after (\d+) estimates \((\d+) model round trips\)", est)
    if not m or int(m.group(2)) < 1: errors.append(f"{rig}: estimator made no model round trip")
    else:
        round_trips += int(m.group(2))
        print(f"ok: {rig}: estimator {m.group(1)} estimates, {m.group(2)} round trips to the compute node")
    # Isolation: everything in rig/<rig> is this rig's rock.
    bodies = {}
    for line in open(os.path.join(d, "RockPose.jsonl")):
        b = json.loads(line)["body_id"]
        bodies[b] = bodies.get(b, 0) + 1
    if set(bodies) != {body}: errors.append(f"{rig}: RockPose bodies in rig/{rig}: {bodies}, want only {body}")
    if bodies.get(body, 0) < 100: errors.append(f"{rig}: only {bodies.get(body, 0)} RockPose samples monitored")
    print(f"ok: {rig}: {sum(bodies.values())} RockPose samples in rig/{rig}, bodies {sorted(bodies)}")
    # Control: the other rig's samples do reach this node (in their own partition).
    seen = [json.loads(l)["body_id"] for l in open(os.path.join(d, f"RockPose.from-{other}.jsonl"))]
    if not seen or set(seen) != {other_body}:
        errors.append(f"{rig}: from {rig}'s node, rig/{other} RockPose bodies {sorted(set(seen))}, want [{other_body}]")
    else:
        print(f"ok: {rig}'s node hears rig/{other} ({len(seen)} samples, body {other_body}): isolation is the partition's")
served = re.search(r"stopped after (\d+) requests", open(os.path.join(run, "compute", "logs", "model_server.log")).read())
if not served or int(served.group(1)) < round_trips:
    errors.append(f"model server served {served.group(1) if served else 'no'} requests, estimators made {round_trips}")
else:
    print(f"ok: one model server served {served.group(1)} requests for both rigs")
if errors:
    print("\n".join("FAIL: " + e for e in errors), file=sys.stderr)
    sys.exit(1)
EOF

# --- 3: unicast peers, then SIGINT --------------------------------------------
[ -n "$model" ] || model=$cache/model.pb
new_id id2
t0=$SECONDS
# A background job of a script ignores SIGINT; python restores it so the
# runner sees Ctrl-C as from a terminal.
"$py" - "$runner" "$id2" "$tmp/uni" "$bin" "$model" "$cache/soil" <<'EOF' >"$tmp/uni.log" 2>&1 || { cat "$tmp/uni.log"; fail "unicast run"; }
import os, signal, subprocess, sys, time
runner, rid, out, bin_dir, model, soil = sys.argv[1:]
p = subprocess.Popen([runner, "run", "--id", rid, "--out", out, "--bin", bin_dir, "--model", model,
                      "--rigs", "rig1", "--controller", "scripted", "--dds", "unicast", "--record", "--hold",
                      "--cache-dir", soil],
                     stderr=subprocess.PIPE, text=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
up = False
deadline = time.time() + 90
for line in p.stderr:
    print(line, end="", flush=True)
    if "all services up" in line:
        up = True
        break
    if time.time() > deadline: break
def probe(node, *args):
    r = subprocess.run([runner, "exec", rid, node, f"{bin_dir}/rockex", "--log-level", "error", *args],
                       capture_output=True, text=True, timeout=30)
    return r.returncode == 0 and r.stdout.strip()
ok = up
if up:
    # compute -> rig1 and rig1 -> compute, over unicast SPDP only.
    a = probe("rig1", "echo", "ModelStatus", "--count", "1", "--timeout", "15")
    b = probe("compute", "--rig", "rig1", "echo", "BucketState", "--volatile", "--count", "1", "--timeout", "15")
    print(f"unicast: rig1 sees ModelStatus: {bool(a)}; compute sees rig1 BucketState: {bool(b)}")
    ok = bool(a) and bool(b)
    # The containers' health probe (deploy/docker/healthcheck.sh) against
    # the live services, and against a rig that does not exist.
    health = os.path.join(os.path.dirname(runner), "..", "docker", "healthcheck.sh")
    def healthy(node, service, rig="rig1"):
        env = [f"ROCKEX_CLI={bin_dir}/rockex", f"ROCKEX_RIG={rig}", "ROCKEX_SERVER_ID=compute",
               f"ROCKEX_RECORD_DIR={out}/rig1/recordings", "ROCKEX_HEALTH_WAIT_S=3"]  # secure: the handshake first
        return subprocess.run([runner, "exec", rid, node, "env", *env, "sh", health, service],
                              capture_output=True, timeout=30).returncode == 0
    results = {sv: healthy("compute" if sv == "model_server" else "rig1", sv) for sv in
               ("model_server", "rig_sim", "arm_driver", "mocap_bridge", "estimator", "optimizer", "recorder")}
    ghost = healthy("rig1", "estimator", rig="rig9")
    print(f"health probes: {results}; a rig9 estimator: {ghost}")
    ok = ok and all(results.values()) and not ghost
# The processes of the run, to check none outlives it.
pids = []
for ns in subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout.split("\n"):
    ns = ns.split(" ")[0]
    if ns.startswith(f"rockex-{rid}-"):
        pids += [int(x) for x in subprocess.run(["ip", "netns", "pids", ns], capture_output=True, text=True).stdout.split()]
print(f"{len(pids)} processes in the run's namespaces")
ok = ok and len(pids) >= 5
p.send_signal(signal.SIGINT)
try:
    rest = p.communicate(timeout=60)[1]
except subprocess.TimeoutExpired:
    p.kill(); rest = p.communicate()[1]; ok = False
print(rest, end="")
print(f"runner exit {p.returncode}")
alive = []
for pid in pids:
    try:
        os.kill(pid, 0); alive.append(pid)
    except ProcessLookupError:
        pass
if alive:
    print(f"FAIL: processes {alive} outlived the run"); ok = False
sys.exit(0 if ok and p.returncode == 130 else 1)
EOF
cat "$tmp/uni.log"
ok "unicast discovery between compute and rig1, every health probe passes (and fails for a missing rig), SIGINT exits 130 ($((SECONDS - t0)) s)"
[ -z "$(left_behind "$id2")" ] || fail "SIGINT left namespaces: $(left_behind "$id2")"
grep -q "stopped after" "$tmp/uni/compute/logs/model_server.log" || fail "model server was not stopped cleanly on SIGINT"
ok "SIGINT: no namespace, no process left; services stopped cleanly"

# --- 4: cleanup of a stale run ----------------------------------------------------
new_id id3
# A run whose runner died (kill -9): a namespace with a process in it and no
# state. The process is detached (not our child) and holds none of our output.
ip netns add "rockex-$id3-rig1"
( ip netns exec "rockex-$id3-rig1" sleep 300 </dev/null >/dev/null 2>&1 & )
sleep 0.3
stale=$(ip netns pids "rockex-$id3-rig1")
[ -n "$stale" ] || fail "could not start the stale process"
out=$("$runner" cleanup 2>&1) || { echo "$out"; fail "cleanup exited non-zero"; }
echo "$out"
grep -q "cleaned up $id3" <<<"$out" || fail "cleanup did not report the stale run $id3"
[ -z "$(left_behind "$id3")" ] || fail "cleanup left $(left_behind "$id3")"
sleep 0.2
for p in $stale; do   # gone, or a zombie waiting for its (reparented) parent to reap it
  st=$(awk '{print $3}' "/proc/$p/stat" 2>/dev/null || true)
  [ -z "$st" ] || [ "$st" = Z ] || fail "cleanup left the stale run's process $p (state $st)"
done
ok "cleanup removed stale run $id3 (namespace and its process)"
rm -rf "$tmp"
