#!/usr/bin/env bash
# DDS Security across network namespaces (issue 20): the deploy/netns
# topology (compute node with the model server, node rig1 with every rig
# service, each its own identity of a PKI made here by `rockex security
# init --rigs rig1,rig2`) plus a node `intruder` on the same bridge that
# runs no service. From the intruder's node:
#  1. an unauthenticated participant sees none of rig1's topics (`rockex
#     topics`), while the observer identity from the same node does (the
#     network is there: the separation is DDS Security's);
#  2. its BucketCommand writer never matches the arm driver's reader;
#  3. a valid identity of another rig (rig2/optimizer, as a second rig's
#     optimizer started with the wrong --rig) cannot create rig1's
#     BucketCommand writer, nor can the operator identity;
#  4. rig1's arm has not moved and completed nothing (BucketState before and
#     after);
#  5. then rig1 runs a campaign trial (`rockex campaign --no-spawn`, as the
#     operator identity, which quiesces without commanding the arm) to a
#     verdict, every service authenticated as its own identity.
# The intruder is tests/system/security/security_peer (ROCKEX_SECURITY_PEER).
# Needs root and `ip netns` (exit 77 otherwise). About 60-80 s.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
# shellcheck source=../deploy/netns_lib.sh
. "$here/../deploy/netns_lib.sh"
peer=${ROCKEX_SECURITY_PEER:?ROCKEX_SECURITY_PEER not set}
netns_prereqs
t0=$SECONDS

tmp=$(mktemp -d "$cache/security.XXXXXX")
pki=$tmp/pki
"$bin/rockex" security init --out "$pki" --rigs rig1,rig2 --domain 0 >"$tmp/init.log" 2>&1 ||
  { cat "$tmp/init.log"; fail "rockex security init"; }

# A model the server loads at once: the netns tests' cached one, else 40 rows
# of smooth synthetic motion trained here in a second or two (the scripted
# controller does not use it; the estimator's predict steps do).
model=${ROCKEX_DEPLOY_MODEL:-}
[ -n "$model" ] || { [ -f "$cache/model.pb" ] && model=$cache/model.pb; } || true
if [ -z "$model" ]; then
  "$py" - "$tmp/tiny.csv" <<'EOF'
import math, random, sys
rng = random.Random(17)
u = lambda: rng.uniform(-1, 1)
with open(sys.argv[1], "w") as f:
    f.write("x_rb,z_rb,theta_r,theta_b,lambda_r,phi,dL_b,dtheta_b,dx_rb,dz_rb,dtheta_r\n")
    for _ in range(40):
        xi = [0.1 * u(), 0.05 * u(), 0.3 * u(), 0.2 * u(), 0.1 + 0.05 * u(), 1.5 * u(), 0.01 + 0.01 * u(), 0.05 * u()]
        y = [0.5 * xi[6] * math.cos(xi[5]), 0.3 * xi[6] * math.sin(xi[5]), 0.2 * xi[7]]
        f.write(",".join(repr(v) for v in xi + y) + "\n")
EOF
  "$bin/rockex" train --data "$tmp/tiny.csv" --out "$tmp/tiny.pb" --restarts 1 >"$tmp/train.log" 2>&1 ||
    { cat "$tmp/train.log"; fail "training the tiny model"; }
  model=$tmp/tiny.pb
fi

id=$(netns_run_id s)
hold_start "$id" "$tmp" --rigs rig1 --model "$model" --controller scripted --max-steps 40 \
  --security "$pki" --extra-nodes intruder --cache-dir "$cache/soil"
grep -q "DDS Security: on, PKI $pki" "$tmp/runner.log" || fail "the runner did not report DDS Security on"

# peer_in NODE IDENTITY ARGS...: security_peer on rig1 as IDENTITY ("-": no
# identity, a plain participant); stdout in OUT, stderr in ERR, exit in RC.
peer_in() {
  local node=$1 who=$2; shift 2
  local envs=(env ROCKEX_IDENTITY="$who")
  [ "$who" != - ] || envs=(env -u ROCKEX_SECURITY)
  RC=0
  OUT=$(nexec "$node" "${envs[@]}" "$peer" --rig rig1 --log-level warn "$@" 2>"$tmp/peer.err") || RC=$?
  ERR=$(cat "$tmp/peer.err")
}

# rig_sim's start-up scene begins episode 0, which rig1's optimizer runs at
# once: wait until that episode is over (rig1's last ControllerState is DONE
# or FAILED; a still arm alone is not enough: the optimizer may be waiting
# for its first estimate, seen in CI as 3 s at rest after the approach's
# first move) and the arm idle (mode 0) and still (the same state 3 s
# apart), so "unchanged" below means the intruder moved nothing.
deadline=$((SECONDS + 150))
while :; do
  stage=$(nexec rig1 env ROCKEX_IDENTITY=observer "$bin/rockex" --rig rig1 --log-level warn echo ControllerState \
    --timeout 8 2>/dev/null | tail -n 1 | grep -o '"stage":"[A-Z_]*"' || true)
  [[ "$stage" != *DONE* && "$stage" != *FAILED* ]] || break
  [ $SECONDS -lt $deadline ] || fail "rig1's start-up episode did not end within 150 s (last stage: ${stage:-none})"
  sleep 2
done
echo "rig1's start-up episode is over ($stage)"
before="" deadline=$((SECONDS + 120))
while :; do
  peer_in rig1 observer state --timeout-s 20
  [ "$RC" -eq 0 ] || fail "observer read no BucketState (rc $RC): $OUT $ERR"
  [ "$OUT" != "$before" ] || [[ "$OUT" != *" 0" ]] || break
  [ $SECONDS -lt $deadline ] || fail "rig1's arm did not come to rest within 120 s: $OUT"
  before=$OUT
  sleep 3
done
echo "rig1 before: $before"

# 1. Unauthenticated: no rig topic; the observer from the same node: rig1's.
plain_topics=$(nexec intruder env -u ROCKEX_SECURITY "$bin/rockex" --log-level warn topics --json --wait 3)
if grep -q 'rig/rig1' <<<"$plain_topics"; then echo "$plain_topics"; fail "a plain participant sees rig/rig1 topics"; fi
secure_topics=$(nexec intruder "$bin/rockex" --log-level warn topics --json --wait 10)
grep -q 'rig/rig1' <<<"$secure_topics" || { echo "$secure_topics"; fail "the observer identity sees no rig/rig1 topic"; }
ok "from the intruder's node: a plain participant sees no rig/rig1 topic, the observer identity does"

# 2. Its BucketCommand never matches the arm driver.
peer_in intruder - command --match-timeout-s 4
[ "$RC" -eq 0 ] && grep -q '^matched 0$' <<<"$OUT" || fail "plain intruder: rc $RC, '$OUT' $ERR"
ok "a plain intruder's BucketCommand writer matched no reader"

# 3. Another rig's identity, and the operator: no writer at all.
for who in rig2/optimizer operator; do
  peer_in intruder "$who" command
  [ "$RC" -eq 2 ] || fail "$who: exit $RC (want 2, refused): $OUT $ERR"
  grep -q "BucketCommand in partition 'rig/rig1': not allowed by DDS Security" <<<"$ERR" ||
    fail "$who: not the refusal expected: $ERR"
  ok "$who cannot create rig1's BucketCommand writer: $(head -c 160 <<<"$ERR")..."
done

# 4. The arm is where it was and completed nothing.
peer_in rig1 observer state --timeout-s 20
[ "$RC" -eq 0 ] || fail "observer read no BucketState afterwards"
[ "$OUT" = "$before" ] || fail "rig1's arm changed: before '$before', after '$OUT'"
ok "rig1's BucketState unchanged: $OUT"

# 5. A campaign trial to a verdict, every service its own identity.
mkdir -p "$tmp/rig1/campaign"
nexec rig1 "$bin/rockex" --rig rig1 --log-level info campaign --no-spawn --controller scripted --small --trials 1 \
  --trial-timeout 90 --out "$tmp/rig1/campaign" >"$tmp/rig1/campaign.log" 2>&1 ||
  { tail -20 "$tmp/rig1/campaign.log"; fail "campaign exited non-zero"; }
"$py" - "$tmp" <<'EOF'
import csv, os, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(d, "rig1", "campaign", "trials.csv"))))
errors = []
if len(rows) != 1: errors.append(f"{len(rows)} trials, want 1")
for r in rows:
    if r["success"] not in ("0", "1") or r["final_stage"] not in ("STAGE_DONE", "STAGE_FAILED") or "timed out" in r["reason"]:
        errors.append(f"no verdict: {r}")
    else:
        print(f"ok: secure trial: {r['rock_id']} {r['final_stage']} success={r['success']} ({r['reason']}, {r['steps']} steps)")
for node, service, identity in [("rig1", s, "rig1/" + s) for s in ("rig_sim", "arm_driver", "mocap_bridge", "estimator", "optimizer")] + \
        [("compute", "model_server", "compute/model_server")]:
    log = open(os.path.join(d, node, "logs", service + ".log")).read()
    if "DDS Security: identity " + identity not in log: errors.append(f"{node}/{service} did not authenticate as {identity}")
camp = open(os.path.join(d, "rig1", "campaign.log")).read()
if "identity operator may not write BucketCommand" not in camp: errors.append("the campaign (operator) had a BucketCommand writer")
if errors:
    print("\n".join("FAIL: " + e for e in errors), file=sys.stderr)
    sys.exit(1)
print("ok: every service authenticated as its own identity; the campaign ran as operator without a BucketCommand writer")
EOF
hold_stop
rm -rf "$tmp"
echo "netns security test: $((SECONDS - t0)) s"
