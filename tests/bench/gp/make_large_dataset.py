#!/usr/bin/env python3
"""A large rock-motion dataset for the sparse GP's scale figure (issue 19).

No simulator collection of tens of thousands of rows exists (`rockex collect`
takes about 10 min of CPU per 1000 rows), so this builds one from a real one:

  1. the real rows, kept as they are (their episode and rock_id too);
  2. an exact GP fitted to them (`rockex train --restarts 1`);
  3. new inputs: a real row chosen at random, each continuous input moved by
     Gaussian noise of --jitter times that input's standard deviation over
     the real rows; lambda_r (the rock length, one value per rock) and any
     constant input are kept, so the new rows stay near the data and on a
     real rock;
  4. new outputs: the GP's predictive mean there plus Gaussian noise of the
     GP's fitted noise variance (`rockex model-info --json`), per output.

Each group of 25 new rows gets a new episode id (from 1000000 up), the
source row's rock_id. Deterministic for a given --seed.

  make_large_dataset.py --rockex build/bin/rockex --data runs/random2100.csv \
      --rows 20000 --out /tmp/rows20000.csv
"""
import argparse
import csv
import json
import math
import os
import random
import subprocess
import sys
import tempfile

INPUTS = ["x_rb", "z_rb", "theta_r", "theta_b", "lambda_r", "phi", "dL_b", "dtheta_b"]
OUTPUTS = ["dx_rb", "dz_rb", "dtheta_r"]
KEEP = {"lambda_r"}  # one value per rock: not jittered


def run(argv):
    print("make_large_dataset: " + " ".join(argv), file=sys.stderr)
    return subprocess.run(argv, check=True, stdout=subprocess.PIPE, text=True).stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rockex", required=True)
    ap.add_argument("--data", required=True, help="real dataset CSV (with episode,rock_id)")
    ap.add_argument("--rows", type=int, default=20000, help="rows of the result, real ones included")
    ap.add_argument("--jitter", type=float, default=0.1, help="input noise, in standard deviations of each input")
    ap.add_argument("--seed", type=int, default=19)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()

    with open(a.data) as f:
        real = list(csv.DictReader(f))
    extra = a.rows - len(real)
    if extra < 0:
        sys.exit("--rows is below the real rows' count")
    rng = random.Random(a.seed)
    n = len(real)
    sd, lo, hi = {}, {}, {}
    for c in INPUTS:
        v = [float(r[c]) for r in real]
        m = sum(v) / n
        sd[c] = math.sqrt(sum((x - m) ** 2 for x in v) / max(n - 1, 1))
        lo[c], hi[c] = min(v), max(v)

    with tempfile.TemporaryDirectory(prefix="rockex-large-") as tmp:
        model = os.path.join(tmp, "exact.pb")
        run([a.rockex, "train", "--data", a.data, "--out", model, "--restarts", "1", "--seed", str(a.seed)])
        info = json.loads(run([a.rockex, "model-info", "--model", model, "--json"]))
        noise = [o["noise_variance"] for o in info["outputs"]]
        print(f"make_large_dataset: GP noise variances {noise}", file=sys.stderr)

        sources, xs = [], []
        for _ in range(extra):
            r = real[rng.randrange(n)]
            x = [float(r[c]) if (c in KEEP or sd[c] == 0.0)
                 else min(hi[c], max(lo[c], float(r[c]) + a.jitter * sd[c] * rng.gauss(0, 1))) for c in INPUTS]
            sources.append(r)
            xs.append(x)
        xin, yout = os.path.join(tmp, "x.csv"), os.path.join(tmp, "y.csv")
        with open(xin, "w") as f:
            f.write(",".join(INPUTS) + "\n")
            for x in xs:
                f.write(",".join(repr(v) for v in x) + "\n")
        run([a.rockex, "predict", "--model", model, "--input", xin, "--out", yout])
        with open(yout) as f:
            rows = list(csv.reader(f))[1:]  # mean x 3, variance x 3

    header = INPUTS + OUTPUTS + ["episode", "rock_id"]
    with open(a.out, "w") as f:
        f.write(",".join(header) + "\n")
        for r in real:
            f.write(",".join(r[c] for c in header) + "\n")
        for i, (r, x, p) in enumerate(zip(sources, xs, rows)):
            y = [float(p[j]) + math.sqrt(noise[j]) * rng.gauss(0, 1) for j in range(3)]
            f.write(",".join(repr(v) for v in x + y) + f",{1000000 + i // 25},{r['rock_id']}\n")
    print(f"make_large_dataset: wrote {a.rows} rows ({n} real, {extra} generated) to {a.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
