#!/usr/bin/python3
"""scikit-learn baseline for tests/bench/gp/gp_bench.cc.

usage:
  build/bench/gp_bench --write_data=DIR        # the same synthetic data as the benchmark
  OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 /usr/bin/python3 sklearn_baseline.py DIR [N ...]

For each N (default 250 500 1000 2000): fits output dx_rb with
GaussianProcessRegressor, kernel ConstantKernel * RBF(8 length scales) +
WhiteKernel, one optimiser start (like BM_TrainOneOutput: restarts = 1), on
standardised inputs and normalize_y=True with the same bounds as rockex
(training.h); reports fit time and the NLL in raw output units, total and
per point, comparable with the benchmark's `nll` counter. Then times
predicting mean and std of 11 points for 3 outputs with fixed
hyperparameters (like BM_PredictBatch/N/11).
Needs python3-sklearn (apt-get install -y python3-sklearn).
"""
import sys
import time

import numpy as np
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel


def load(path):
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return data[:, :8], data[:, 8:11]


# The benchmark's TypicalHyperparameters() (raw units).
SF2 = [1e-4, 5e-5, 1e-3]
SN2 = [2.5e-7, 2.5e-7, 2.5e-5]
LS = [0.1, 0.06, 0.8, 2.0, 0.07, 1.5, 0.02, 0.2]


def fit_one(x, y):
    xs = (x - x.mean(axis=0)) / x.std(axis=0)
    kernel = (ConstantKernel(1.0, (1e-4, 1e3)) * RBF(length_scale=[2.0] * 8, length_scale_bounds=(1e-2, 1e3))
              + WhiteKernel(0.1, (1e-6, 10.0)))
    gp = GaussianProcessRegressor(kernel=kernel, normalize_y=True, n_restarts_optimizer=0)
    t0, c0 = time.perf_counter(), time.process_time()
    gp.fit(xs, y)
    dt, dc = time.perf_counter() - t0, time.process_time() - c0
    nll_raw = -gp.log_marginal_likelihood_value_ + len(y) * np.log(y.std())
    return dt, dc, nll_raw, gp.kernel_


def predict_time(x, y, q, reps):
    models = []
    for j in range(3):
        k = ConstantKernel(SF2[j], "fixed") * RBF(LS, "fixed") + WhiteKernel(SN2[j], "fixed")
        models.append(GaussianProcessRegressor(kernel=k, optimizer=None, normalize_y=False).fit(x, y[:, j]))
    for m in models:  # warm-up
        m.predict(q, return_std=True)
    t0 = time.perf_counter()
    for _ in range(reps):
        for m in models:
            m.predict(q, return_std=True)
    return (time.perf_counter() - t0) / reps


def main():
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    d = sys.argv[1]
    sizes = [int(s) for s in sys.argv[2:]] or [250, 500, 1000, 2000]
    q, _ = load(d + "/query_11.csv")
    print("N,fit_wall_s,fit_cpu_s,nll_total,nll_per_point,predict11_3out_wall_us")
    for n in sizes:
        x, y = load("%s/synthetic_%d.csv" % (d, n))
        dt, dc, nll, kernel = fit_one(x, y[:, 0])
        pt = predict_time(x, y, q, 200 if n <= 1000 else 50)
        print("%d,%.4f,%.4f,%.6f,%.6f,%.1f" % (n, dt, dc, nll, nll / n, pt * 1e6), flush=True)
        print("  kernel: %s" % kernel, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
