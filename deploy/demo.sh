#!/usr/bin/env bash
# The main job end to end on the simulator, every service its own process
# over DDS: collect training data with random bucket motions (paper V.B),
# train the GP, then run capture campaigns with the GP controller and with
# the scripted baseline, and print the success table (paper Table II).
#   deploy/demo.sh [--quick]      --quick: fewer episodes and trials, small pit
# Leaves the model at models/demo.pb and everything else under runs/demo/.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
quick=0
for a in "$@"; do
  case "$a" in
    --quick) quick=1 ;;
    -h|--help) sed -n 2,7p "$0"; exit 0 ;;
    *) echo "demo.sh: unknown option '$a'" >&2; exit 2 ;;
  esac
done
"$here/deploy/setup.sh"
cd "$here"
bin=build/bin
out=runs/demo
mkdir -p models "$out"
# A DDS domain of our own, so a demo does not talk to anything else running.
export ROCKEX_DOMAIN=${ROCKEX_DOMAIN:-$(( 100 + $$ % 100 ))}
cache="$out/soil-cache"
if [ "$quick" -eq 1 ]; then
  episodes=6; steps=20; trials=3; collect_small=(--sim-small); small=(--small)
else
  # 1000 rows: with 500 (25 x 20) the GP stalled at the step limit in 3 of
  # 10 flat trials (session 13), where the data near the rock is thin.
  episodes=40; steps=25; trials=10; collect_small=(); small=()
fi

echo "== 1/4 collecting $episodes training episodes of $steps random bucket motions (two training rocks)"
# The dataset is every recording in the directory: drop an earlier demo's
# (another pit size, the same seed) so the model is trained on this run's only.
rm -rf "$out/recordings"
"$bin/rockex" collect --episodes "$episodes" --steps "$steps" --rocks train_small,train_large \
  --out "$out/recordings" --spawn-rig --sim-arg="--cache-dir=$cache" "${collect_small[@]}"
echo "== 2/4 extracting the dataset"
"$bin/rockex" dataset --in "$out/recordings" --out "$out/dataset.csv"
echo "== 3/4 training the GP (3 outputs, 8-D ARD)"
"$bin/rockex" train --data "$out/dataset.csv" --out models/demo.pb --restarts 2
"$bin/rockex" model-info --model models/demo.pb
"$bin/rockex" control-map --model models/demo.pb --out "$out/fig7"
echo "== 4/4 capture campaigns ($trials trials each), GP controller and scripted baseline"
for ctl in gp scripted; do
  "$bin/rockex" campaign --condition train-rocks-flat --trials "$trials" --model models/demo.pb \
    --controller "$ctl" --out "$out/campaign-$ctl" --cache-dir "$cache" "${small[@]}"
done
echo
echo "== results (paper Table II, training rocks on flat soil: 1.00)"
for ctl in gp scripted; do
  python3 - "$out/campaign-$ctl/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"{s['condition']:24s} {s['controller']:9s} {s['successes']:3d}/{s['trials']:<3d} "
      f"success {s['success_rate']:.2f}  Wilson 95% [{s['wilson95'][0]:.2f}, {s['wilson95'][1]:.2f}]")
PY
done
echo
echo "model:     models/demo.pb"
echo "dataset:   $out/dataset.csv"
echo "campaigns: $out/campaign-gp/, $out/campaign-scripted/ (trials.csv, trajectories.csv, summary.json, logs/)"
echo "figures:   $out/fig7/control_map.png (Fig. 7), $out/campaign-gp/fig8_trajectories.png and"
echo "           $out/campaign-scripted/fig8_trajectories.png (Fig. 8)"
