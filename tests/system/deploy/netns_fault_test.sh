#!/usr/bin/env bash
# Service faults on network namespaces (deploy/netns): one model server in
# `compute`, rig1 with a recorder, a 5-trial GP campaign. During trial 1's,
# 2's and 3's ENGAGE, in turn, the estimator, the optimizer and the mocap
# bridge get SIGKILL and are restarted 4 s later (the bridge once the episode
# has failed, at most 19 s) with their own command lines. Asserts, for each fault:
#  1. the arm stops safely: IDLE or HOLDING within STOP_BOUND_S = 1.25 s of
#     rig time after the kill (BucketState stamps: one ENGAGE step's
#     duration_s, 1 s, plus 10 servo periods between BucketStates and
#     margin: 0.25 s; on the wall clock the simulator may run
#     several times slower than real time when the 2 cores are loaded, so
#     wall-clock stop times from the arm driver's log are reported, not
#     bounded), and still at rest at the restart. Commands are single bounded
#     steps (duration_s <= 1 s of rig time in ENGAGE), so the arm driver needs no command
#     watchdog: the move in flight ends by itself. While the estimator or
#     the optimizer is dead, no new move begins but the one already sent at
#     the kill (within 0.5 s of it) (the optimizer waits for the
#     estimate of the command in flight; a dead optimizer sends nothing).
#     While the mocap bridge is dead the estimator publishes predict-only
#     estimates and the optimizer may go on for up to --max-lost-steps (5)
#     predict-only steps (the GP-UKF tracks through occlusion, by design)
#     before it fails the episode: at most that many new bounded moves;
#  2. the rig recovers: the campaign ends with 5 trials, each with a
#     verdict, exit 0, and the last trial (after every restart) ran ENGAGE
#     steps from model predictions on live estimates;
#  3. the recorder lost nothing: its summary line says dropped=0 lost=0.
# Needs root and `ip netns` (exit 77 otherwise). About 90-120 s.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=netns_lib.sh
. "$here/netns_lib.sh"
netns_prereqs
netns_model
STOP_BOUND_S=${ROCKEX_FAULT_STOP_BOUND_S:-1.25}
RESTART_AFTER_S=4
MAX_LOST_STEPS=5   # rockex-optimizer --max-lost-steps default
TRIALS=5

tmp=$(mktemp -d "$cache/fault.XXXXXX")
id=$(netns_run_id k)
t0=$SECONDS
hold_start "$id" "$tmp" --rigs rig1 "${MODEL_ARGS[@]}" --controller gp --max-steps 25 --record \
  --cache-dir "$cache/soil"

# Receive-time stamped monitors (wall s), so stop times are on the kill's clock.
stamped() {  # stamped NAME CMD...: CMD's stdout lines prefixed with the wall time
  local name=$1; shift
  "$runner" exec "$id" "$@" 2>"$tmp/$name.err" |
    "$py" -u -c 'import sys, time
for l in sys.stdin: sys.stdout.write(f"{time.time():.3f} {l}")' >"$tmp/$name.out" &
  bg_pids+=($!)
}
stamped bucket rig1 "$bin/rockex" --rig rig1 --log-level warn echo BucketState --volatile
stamped cs rig1 "$bin/rockex" --rig rig1 --log-level warn echo ControllerState --volatile
sleep 1
mkdir -p "$tmp/rig1/campaign"
"$runner" exec "$id" rig1 "$bin/rockex" --rig rig1 campaign --no-spawn --controller gp --small --trials $TRIALS \
  --trial-timeout 45 --out "$tmp/rig1/campaign" >"$tmp/rig1/campaign.log" 2>&1 &
camp=$!

# wait_engage EPISODE: ControllerState of that episode in ENGAGE.
wait_engage() {
  local deadline=$((SECONDS + 90))
  until grep -q "\"episode\":$1,.*\"stage\":\"STAGE_ENGAGE\"" "$tmp/cs.out" 2>/dev/null; do
    kill -0 "$camp" 2>/dev/null || { cat "$tmp/rig1/campaign.log"; fail "campaign ended before episode $1's ENGAGE"; }
    [ $SECONDS -lt $deadline ] || fail "episode $1 reached no ENGAGE within 90 s"
    sleep 0.1
  done
}
: >"$tmp/faults.txt"
ep=1
for service in estimator optimizer mocap_bridge; do
  wait_engage $ep
  sleep 0.3   # a step or two into ENGAGE: a move is likely in flight
  kill9 rig1 "$service"
  t_kill=$KILL_T
  sleep $RESTART_AFTER_S
  # The mocap bridge stays dead until the optimizer has used up its
  # predict-only steps and failed the episode: --max-lost-steps (5) steps,
  # each waiting the estimator's --pose-wait-s (2 s) for the frame that
  # never comes, about 10.6 s after the kill (a 10 s bound restarted the
  # bridge just as the 5th move began). Up to 19 s.
  if [ "$service" = mocap_bridge ]; then
    for _ in $(seq 1 150); do
      grep -qE "\"episode\":$ep,.*\"stage\":\"STAGE_(FAILED|DONE)\"" "$tmp/cs.out" && break
      sleep 0.1
    done
  fi
  t_restart=$(now_s)   # from here on the restarted service may act
  restart rig1 "$service"
  echo "$service $t_kill $t_restart $ep" >>"$tmp/faults.txt"
  echo "episode $ep: SIGKILL $service at $t_kill, restarted at $t_restart"
  ep=$((ep + 1))
done

rc=0
timeout 300 tail --pid="$camp" -f /dev/null || true
wait "$camp" || rc=$?
cat "$tmp/rig1/campaign.log"
[ "$rc" -eq 0 ] || fail "campaign exited $rc"
hold_stop   # the recorder stops last and prints its summary

"$py" - "$tmp" "$STOP_BOUND_S" "$TRIALS" "$MAX_LOST_STEPS" <<'EOF'
import csv, datetime, json, os, re, sys
d, bound, trials, max_lost = sys.argv[1], float(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
errors = []
# The arm driver's own mode transitions (its log, wall clock in ms).
modes = []
for l in open(os.path.join(d, "rig1", "logs", "arm_driver.log")):
    m = re.match(r"\[(\S+ \S+)\].*mode (\w+) -> (\w+)", l)
    if m: modes.append((datetime.datetime.strptime(m.group(1), "%Y-%m-%d %H:%M:%S.%f").timestamp(), m.group(2), m.group(3)))
rest = ("IDLE", "HOLDING")
bucket = []  # (wall receive time, rig clock s, mode)
for l in open(os.path.join(d, "bucket.out")):
    t, _, js = l.partition(" ")
    try:
        b = json.loads(js); bucket.append((float(t), b["stamp_ns"] * 1e-9, b["mode"].replace("BUCKET_", "")))
    except ValueError: pass
for line in open(os.path.join(d, "faults.txt")):
    service, t_kill, t_restart, ep = line.split()
    t_kill, t_restart = float(t_kill), float(t_restart)
    prior = [b for t, a, b in modes if t < t_kill]
    state = prior[-1] if prior else "IDLE"
    rest_at = [t for t, a, b in modes if t_kill <= t < t_restart and b in rest]
    stop_s = 0.0 if state in rest else (rest_at[0] - t_kill if rest_at else None)
    new_moves = [t - t_kill for t, a, b in modes if t_kill <= t < t_restart and b == "MOVING"]
    last = [(t, b) for t, a, b in modes if t < t_restart]
    at_restart = last[-1][1] if last else "IDLE"
    final_rest = max(0.0, last[-1][0] - t_kill) if last and at_restart in rest else None
    print(f"{service} killed in episode {ep} (arm {state}): at rest "
          f"{'never' if stop_s is None else f'{stop_s:.2f} s'} after the kill; {len(new_moves)} moves begun "
          f"before the restart ({', '.join(f'{x:.2f} s' for x in new_moves) or '-'}); arm {at_restart} at the restart "
          f"{t_restart - t_kill:.1f} s after the kill" +
          (f", at rest for good {final_rest:.2f} s after the kill" if new_moves and final_rest is not None else ""))
    # The same stop on the rig clock: the first IDLE/HOLDING BucketState after the kill against the last
    # state before it (which is up to 10 servo periods old: an overestimate).
    before = [x for x in bucket if x[0] < t_kill]
    after = [x for x in bucket if t_kill <= x[0] < t_restart and x[2] in rest]
    rig_stop = None
    if before and before[-1][2] in rest: rig_stop = 0.0
    elif before and after: rig_stop = after[0][1] - before[-1][1]
    print(f"  on the rig clock: at rest {'never' if rig_stop is None else f'{rig_stop:.2f} s'} after the kill")
    if stop_s is None: errors.append(f"{service}: the arm never came to rest before the restart")
    if rig_stop is None or rig_stop > bound:
        errors.append(f"{service}: arm not at rest within {bound} s of rig time after the kill ({rig_stop})")
    # A message the victim had already sent when the kill landed is not a
    # move begun while it was dead: the kill instant is taken just before
    # the signal, and an estimate (or command) published in those
    # milliseconds starts one move right after it (seen: the optimizer's
    # decision 3 ms after t_kill on the estimator's last estimate). So one
    # move within IN_FLIGHT_S of the kill is the one in flight; every other
    # counts. A dead estimator or optimizer can cause no second one.
    IN_FLIGHT_S = 0.5
    in_flight = [x for x in new_moves if x < IN_FLIGHT_S][:1] if service != "mocap_bridge" else []
    counted = [x for x in new_moves if x not in in_flight]
    allowed = max_lost if service == "mocap_bridge" else 0
    if len(counted) > allowed:
        errors.append(f"{service}: {len(counted)} moves begun while it was dead (allowed {allowed}; "
                      f"{len(in_flight)} in flight at the kill not counted)")
    if at_restart not in rest: errors.append(f"{service}: arm {at_restart} at the restart")
rows = list(csv.DictReader(open(os.path.join(d, "rig1", "campaign", "trials.csv"))))
if len(rows) != trials: errors.append(f"{len(rows)} trials in trials.csv, want {trials}")
for r in rows:
    if r["success"] not in ("0", "1") or not r["reason"]: errors.append(f"trial {r['trial']} has no verdict: {r}")
    print(f"trial {int(r['trial']) + 1}: {r['rock_id']} {r['final_stage']} steps {r['steps']} success={r['success']} ({r['reason']})")
cs = []
for l in open(os.path.join(d, "cs.out")):
    try: cs.append(json.loads(l.partition(" ")[2]))
    except ValueError: pass
live = [c for c in cs if c["episode"] == trials and c["stage"] == "STAGE_ENGAGE" and "argmin" in c["reason"]]
print(f"trial {trials}: {len(live)} ENGAGE steps from predictions on live estimates")
if not live: errors.append(f"trial {trials} (after every restart) made no ENGAGE step from a prediction")
rec = open(os.path.join(d, "rig1", "logs", "recorder.log")).read()
m = re.search(r"summary messages=(\d+) bytes=\d+ dropped=(\d+) lost=(\d+)", rec)
if not m: errors.append("recorder printed no summary line")
else:
    print(f"recorder: {m.group(1)} messages, dropped={m.group(2)} lost={m.group(3)}")
    if int(m.group(2)) or int(m.group(3)): errors.append(f"recorder dropped {m.group(2)}, lost {m.group(3)}")
if errors:
    print("\n".join("FAIL: " + e for e in errors), file=sys.stderr); sys.exit(1)
print(f"ok: the arm was at rest within {bound} s of every kill, every trial has a verdict, the recorder lost nothing")
EOF
echo "fault test: $((SECONDS - t0)) s"
[ -n "${ROCKEX_KEEP_TMP:-}" ] || rm -rf "$tmp"
