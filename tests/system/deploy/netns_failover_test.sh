#!/usr/bin/env bash
# Model-server failover on network namespaces (deploy/netns, --replicas 2):
# replicas in nodes `compute` and `compute2`, rig1 runs a 2-trial GP
# campaign (`rockex campaign --no-spawn`) against them. Early in trial 1's
# ENGAGE the replica the rig is using (the one whose ModelStatus
# requests_served grows) gets SIGKILL. Asserts:
#  1. failover within BOUND_S = 3 s (or 2 timeouts + one measured control
#     step + 0.5 s when steps are slower under load) of the first model call
#     after the kill (a kill inside a 4 s approach move is noticed only at
#     the next call). With two replicas live a call fails over within itself
#     (model_client: the first attempt gets half the 1 s budget, the
#     survivor the rest), so usually no step is lost at all; the bound is
#     for the worst case below. The estimator publishes a
#     non-stale estimate (it needs a prediction, which only the survivor can
#     give) and the optimizer issues an ENGAGE move from a prediction. Why
#     3 s: each client learns of the death from its own call timing out
#     after --predict-timeout-ms (1 s, estimator and optimizer alike), and
#     the control loop is lock-step, so in the worst case the two timeouts
#     come one after the other (2 s; the steps in between are holds, a STOP
#     the arm completes at once); then one step's estimate and optimisation
#     on the survivor (< 0.6 s here). Measured before in-call failover:
#     2.1-2.6 s for the optimizer's first move from a prediction, 1.0-2.6 s
#     for the estimator; with it, calls answered by the survivor ~0.5 s after
#     they began and no step held.
#  2. no control step acts on a stale estimate or a missing prediction:
#     every ControllerState whose reason says stale (or an optimizer/model
#     error) has zero motion and no RELATIVE command; every RELATIVE
#     BucketCommand the optimizer sent belongs to an ENGAGE decision with
#     model round trips and a finite, positive predicted variance, or to an
#     APPROACH move (no model involved);
#  3. both trials end with a verdict (trials.csv), the campaign exits 0;
#  4. the killed replica, restarted with its own command line, publishes a
#     ready ModelStatus again within 15 s.
# Needs root and `ip netns` (exit 77 otherwise). About 60-90 s.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=netns_lib.sh
. "$here/netns_lib.sh"
netns_prereqs
netns_model
BOUND_S=${ROCKEX_FAILOVER_BOUND_S:-3}

tmp=$(mktemp -d "$cache/failover.XXXXXX")
id=$(netns_run_id f)
t0=$SECONDS
hold_start "$id" "$tmp" --replicas 2 --rigs rig1 "${MODEL_ARGS[@]}" --controller gp --max-steps 25 \
  --cache-dir "$cache/soil"

nbg cs rig1 "$bin/rockex" --rig rig1 --log-level warn echo ControllerState --volatile
nbg cmd rig1 "$bin/rockex" --rig rig1 --log-level warn echo BucketCommand --volatile
nbg ms compute "$bin/rockex" --log-level warn echo ModelStatus --volatile
sleep 1
mkdir -p "$tmp/rig1/campaign"
"$runner" exec "$id" rig1 "$bin/rockex" --rig rig1 campaign --no-spawn --controller gp --small --trials 2 \
  --trial-timeout 90 --out "$tmp/rig1/campaign" >"$tmp/rig1/campaign.log" 2>&1 &
camp=$!

# Trial 1 reaches ENGAGE with a model round trip.
deadline=$((SECONDS + 120))
until grep -q '"stage":"STAGE_ENGAGE".*' "$tmp/cs.out" 2>/dev/null &&
      "$py" -c 'import json,sys; sys.exit(0 if any(json.loads(l).get("stage")=="STAGE_ENGAGE" and json.loads(l).get("round_trips",0)>0 for l in open(sys.argv[1]) if l.strip()) else 1)' "$tmp/cs.out"; do
  kill -0 "$camp" 2>/dev/null || { cat "$tmp/rig1/campaign.log"; fail "campaign ended before ENGAGE"; }
  [ $SECONDS -lt $deadline ] || fail "no ENGAGE step within 120 s"
  sleep 0.2
done
# Which replica is in use: requests_served grows over the last status period.
sleep 1.2
victim=$("$py" - "$tmp/ms.out" <<'EOF'
import json, sys
first, last = {}, {}
for l in open(sys.argv[1]):
    try: s = json.loads(l)
    except ValueError: continue
    first.setdefault(s["server_id"], s["requests_served"]); last[s["server_id"]] = s["requests_served"]
grow = {k: last[k] - first[k] for k in last}
print(max(grow, key=lambda k: (grow[k], last[k])))
EOF
)
case $victim in compute|compute2) ;; *) fail "could not tell which replica is in use ($victim)";; esac
survivor=compute2; [ "$victim" = compute ] || survivor=compute
kill9 "$victim" model_server
t_kill=$KILL_T
echo "SIGKILL model server '$victim' at $t_kill (survivor '$survivor')"

rc=0
timeout 240 tail --pid="$camp" -f /dev/null || true
wait "$camp" || rc=$?
cat "$tmp/rig1/campaign.log"
[ "$rc" -eq 0 ] || fail "campaign exited $rc"

# Restart the killed replica; it must say ready again.
restart "$victim" model_server
t_restart=$RESTART_T
nbg ms2 "$survivor" "$bin/rockex" --log-level warn echo ModelStatus --volatile --timeout 15
ready_after=""
for _ in $(seq 1 150); do
  ready_after=$("$py" - "$tmp/ms2.out" "$victim" "$t_restart" <<'EOF'
import json, sys
for l in open(sys.argv[1]):
    try: s = json.loads(l)
    except ValueError: continue
    if s["server_id"] == sys.argv[2] and s["ready"] and s["stamp_ns"] * 1e-9 > float(sys.argv[3]):
        print(f"{s['stamp_ns'] * 1e-9 - float(sys.argv[3]):.2f}"); break
EOF
) || true
  [ -z "$ready_after" ] || break
  sleep 0.1
done
[ -n "$ready_after" ] || fail "restarted replica '$victim' published no ready ModelStatus within 15 s"
ok "restarted replica '$victim' is ready again ${ready_after} s after its process started"

"$py" - "$tmp" "$t_kill" "$BOUND_S" "$victim" <<'EOF'
import csv, json, math, os, re, sys, datetime
d, t_kill, bound, victim = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
errors = []
def stamp(line):
    m = re.match(r"\[(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d{3})\]", line)
    return datetime.datetime.strptime(m.group(1), "%Y-%m-%d %H:%M:%S.%f").timestamp() if m else None
logs = os.path.join(d, "rig1", "logs")
# 1. Failover times from the services' logs (wall clock, ms).
est_stale = est_ok = None
for l in open(os.path.join(logs, "estimator.log")):
    t = stamp(l)
    if t is None or t < t_kill or " step " not in l: continue
    if "[STALE]" in l:
        est_stale = est_stale or t
    elif est_ok is None:
        est_ok = t
opt_hold = opt_ok = None
for l in open(os.path.join(logs, "optimizer.log")):
    t = stamp(l)
    if t is None or t < t_kill: continue
    if " ENGAGE:" in l and "argmin J" in l and opt_ok is None: opt_ok = t
    elif " ENGAGE:" in l and opt_hold is None: opt_hold = t
fmt = lambda t: f"{t - t_kill:.2f} s" if t else "never"
# In-call failovers (model_client: the survivor answered a call the dead
# replica failed): "... answered it N ms after the call began".
failover_calls = []
for name in ("estimator.log", "optimizer.log"):
    for l in open(os.path.join(logs, name)):
        t = stamp(l)
        m = re.search(r"failed a call .* answered it (\d+) ms after the call began", l)
        if t is not None and m and t >= t_kill:
            failover_calls.append((t - int(m.group(1)) / 1000.0, name.split(".")[0], int(m.group(1))))
for t0, who, ms in sorted(failover_calls)[:4]:
    print(f"  in-call failover: {who} call at {fmt(t0)} answered by the survivor after {ms} ms")
# The bound is the two back-to-back predict timeouts plus one control step on
# the survivor. The step is measured in this run (median wall time between
# ENGAGE steps before the kill): on a loaded machine the simulator runs
# several times slower than real time and a 1 s step takes longer.
engage = [stamp(l) for l in open(os.path.join(logs, "optimizer.log")) if " ENGAGE:" in l and "argmin J" in l]
engage = [t for t in engage if t is not None and t < t_kill]
gaps = sorted(b - a for a, b in zip(engage, engage[1:]))
step_s = gaps[len(gaps) // 2] if gaps else 0.6
bound = max(bound, 2.0 + step_s + 0.5)
print(f"bound {bound:.2f} s = 2 x 1 s predict timeout + one control step ({step_s:.2f} s measured) + 0.5 s")
print(f"after the kill: estimator stale estimate {fmt(est_stale)}, estimator back (non-stale) {fmt(est_ok)}, "
      f"optimizer hold {fmt(opt_hold)}, optimizer ENGAGE move from a prediction {fmt(opt_ok)}")
# A client only notices the dead replica at its next call: when the kill
# lands inside a long move (a 4 s approach step) that call comes later.
# Each client's clock starts at its own first call after the kill, i.e. one
# predict timeout before the first stale estimate or held step it produced,
# or the start of its first call the survivor answered. (One clock for both
# failed a run where the estimator called 0.18 s after the kill and the
# optimizer, whose next call came only 2.90 s after it, failed over in
# 504 ms: its move at 3.40 s was "3.22 s after the first call".)
def first_call(own_first_bad, who):
    first = ([own_first_bad - 1.0] if own_first_bad is not None else []) + \
            [t0 for t0, w, _ in failover_calls if w == who]
    return max(t_kill, min(first)) if first else t_kill
t_ref_est, t_ref_opt = first_call(est_stale, "estimator"), first_call(opt_hold, "optimizer")
print(f"first model call after the kill: estimator {t_ref_est - t_kill:.2f} s, optimizer {t_ref_opt - t_kill:.2f} s after it")
if est_ok is None or est_ok - t_ref_est > bound: errors.append(f"estimator did not fail over within {bound:.2f} s of its first call after the kill ({fmt(est_ok)} after the kill)")
if opt_ok is None or opt_ok - t_ref_opt > bound: errors.append(f"optimizer did not fail over within {bound:.2f} s of its first call after the kill ({fmt(opt_ok)} after the kill)")
# 2. Nothing acts on a stale estimate or a missing prediction.
states = [json.loads(l) for l in open(os.path.join(d, "cs.out")) if l.strip()]
cmds = {c["command_id"]: c for c in (json.loads(l) for l in open(os.path.join(d, "cmd.out")) if l.strip())
        if c.get("source") == "optimizer"}
by_cmd = {s["command_id"]: s for s in states if s["command_id"]}
held = from_kill = 0
for s in states:
    r = s["reason"]
    bad = "stale" in r or r.startswith("optimizer:") or "timeout" in r or "model" in r and "error" in r
    if bad:
        held += 1
        from_kill += "predict failed" in r or "prediction failed" in r
        print(f"  hold: episode {s['episode']} step {s['step']} {s['stage']}: {r}")
        c = cmds.get(s["command_id"])
        if s["dl_m"] != 0 or s["dtheta_rad"] != 0 or (c and c["kind"] == "COMMAND_RELATIVE" and (c["dx_m"] or c["dz_m"] or c["dtheta_rad"])):
            errors.append(f"episode {s['episode']} step {s['step']} moved on '{r}': dL {s['dl_m']} dtheta {s['dtheta_rad']} cmd {c}")
moves = 0
for cid, c in cmds.items():
    if c["kind"] != "COMMAND_RELATIVE" or not (c["dx_m"] or c["dz_m"] or c["dtheta_rad"]): continue
    moves += 1
    s = by_cmd.get(cid)
    if s is None: errors.append(f"RELATIVE command {cid} has no ControllerState"); continue
    if s["stage"] == "STAGE_ENGAGE":
        v = s["predicted_variance"]
        if s["round_trips"] < 1 or not all(math.isfinite(x) and x > 0 for x in v) or "argmin" not in s["reason"]:
            errors.append(f"command {cid} moved the arm without a prediction: {s}")
print(f"{len(states)} ControllerState, {held} of them holds on stale/missing inputs (all zero motion), "
      f"{moves} moving RELATIVE commands, each from a prediction")
if from_kill < 1 and not failover_calls:
    errors.append("no step was held for a failed prediction and no call failed over: the kill did not reach the control loop?")
print(f"{from_kill} steps held for a failed prediction, {len(failover_calls)} calls failed over within the call")
# 3. Verdicts.
rows = list(csv.DictReader(open(os.path.join(d, "rig1", "campaign", "trials.csv"))))
if len(rows) != 2: errors.append(f"{len(rows)} trials in trials.csv, want 2")
for r in rows:
    if r["success"] not in ("0", "1") or not r["reason"]: errors.append(f"trial {r['trial']} has no verdict: {r}")
print("trials: " + "; ".join(f"{r['rock_id']} {r['final_stage']} success={r['success']} ({r['reason']})" for r in rows))
if errors:
    print("\n".join("FAIL: " + e for e in errors), file=sys.stderr); sys.exit(1)
print(f"ok: failover within {bound} s, no stale or missing-prediction step moved the arm, every trial has a verdict")
EOF
hold_stop
echo "failover test: $((SECONDS - t0)) s"
[ -n "${ROCKEX_KEEP_TMP:-}" ] || rm -rf "$tmp"
