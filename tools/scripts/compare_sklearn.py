#!/usr/bin/python3
"""commap's sparse GP against scikit-learn's exact GaussianProcessRegressor, side by side.

On the same simulated readings (commap-world sample, office, 6 robots' transmit offsets) of
1000 and 2000 readings, both fit a constant-mean GP: scikit-learn the exact GP with the seed
authors' 4-D isotropic RBF kernel (ConstantKernel * RBF + WhiteKernel on the readings minus their
mean; n_restarts_optimizer=0: one L-BFGS-B run from the same start, or exact fits of 2000 points
would take many minutes), commap-map the sparse map with --mean constant and its default
(reciprocal) kernel at M = 128, and for context the isotropic kernel at M = 128 and 256. All are
scored on the same 10000 held-out pairs drawn with the simulator's noise off: RMSE of the mean
against the noise-free signal, and the mean predictive standard deviation of the signal.
Fit time is the time of hyperparameter search plus posterior, as each library reports it
(scikit-learn: GaussianProcessRegressor.fit, once; commap: the fit inside commap-map fit, the
median of --repeats identical fits). Both run on one thread (BLAS threads set to 1 before numpy
loads), ideally pinned: taskset -c 0.

This is a benchmark, not a test. Needs Debian's python3-sklearn (make compare installs it).
Usage: taskset -c 0 /usr/bin/python3 tools/scripts/compare_sklearn.py [--build build]
       [--sizes 1000,2000] [--out DIR]
"""
import argparse
import hashlib
import json
import os
import statistics
import sys
import time

for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(v, "1")

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gp_data  # noqa: E402


def sklearn_fit_predict(train, test):
    import numpy as np
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel
    x = np.array([r[:4] for r in train])
    y = np.array([r[4] for r in train])
    mu = y.mean()
    kernel = ConstantKernel(25.0, (1e-3, 1e4)) * RBF(10.0, (0.5, 200.0)) + WhiteKernel(4.0, (1e-3, 1e3))
    gp = GaussianProcessRegressor(kernel=kernel, n_restarts_optimizer=0, normalize_y=False)
    t0 = time.perf_counter()
    gp.fit(x, y - mu)
    fit_s = time.perf_counter() - t0
    xt = np.array([r[:4] for r in test])
    # Latent std: predict's std includes the WhiteKernel noise, so remove it.
    mean, std = gp.predict(xt, return_std=True)
    noise = gp.kernel_.k2.noise_level
    latent = np.sqrt(np.maximum(std ** 2 - noise, 0.0))
    # (s2, lengthscale, noise) in full precision, for compare_numpy.py (str() keeps 3 digits).
    theta = [float(v) for v in np.exp(gp.kernel_.theta)]
    return fit_s, list(mean + mu), list(latent), str(gp.kernel_), theta


def sklearn_cached(out, n, train, test, reuse):
    """sklearn_fit_predict, cached in out/sklearn_<n>.json keyed by a hash of the data (the
    exact fit of 2000 readings takes minutes; --reuse-sklearn 1 skips it when the data match)."""
    key = hashlib.sha256(repr((train, test)).encode()).hexdigest()
    path = os.path.join(out, "sklearn_%d.json" % n)
    if reuse and os.path.exists(path):
        with open(path) as f:
            c = json.load(f)
        if c.get("key") == key:
            print("n=%d: scikit-learn results reused from %s (fit measured then)" % (n, path), flush=True)
            return c["fit_s"], c["mean"], c["latent"], c["kernel"]
    print("n=%d: scikit-learn fitting (one L-BFGS-B run, exact GP)..." % n, flush=True)
    r = sklearn_fit_predict(train, test)
    with open(path, "w") as f:
        json.dump({"key": key, "fit_s": r[0], "mean": r[1], "latent": r[2], "kernel": r[3], "theta": r[4]}, f)
    return r[:4]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build")
    ap.add_argument("--env", default="office")
    ap.add_argument("--sizes", default="1000,2000")
    ap.add_argument("--test", type=int, default=10000)
    ap.add_argument("--runs", default="reciprocal:128,isotropic:128,isotropic:256",
                    help="commap's kernel:M pairs to compare (constant mean)")
    ap.add_argument("--repeats", type=int, default=5, help="commap fits per run; the median time is reported")
    ap.add_argument("--with-map-mean", type=int, default=1,
                    help="also fit commap's default map-aware mean at M=128 (for context; 0 to skip)")
    ap.add_argument("--out", default="out/compare_sklearn")
    ap.add_argument("--reuse-sklearn", type=int, default=0,
                    help="1: reuse scikit-learn's cached fit and predictions for identical data")
    ap.add_argument("--budget-ms", type=int, default=60000, help="commap-map fit --budget-ms")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    test_csv = os.path.join(a.out, "test.csv")
    test = gp_data.sample(a.build, a.env, a.test, 1000, test_csv, ["noise_sigma_db=0"])
    truth = [r[4] for r in test]
    rows = []
    for n in [int(s) for s in a.sizes.split(",")]:
        train_csv = os.path.join(a.out, "train_%d.csv" % n)
        train = gp_data.sample(a.build, a.env, n, 1, train_csv)
        commap = []
        runs = [("constant", k, int(v)) for k, v in (s.split(":") for s in a.runs.split(","))]
        if a.with_map_mean:
            runs.append(("map", "reciprocal", 128))
        for mean, kernel, m in runs:
            c_fit, c_mu, c_sd = gp_data.fit_and_predict(a.build, train_csv, test_csv,
                                                         os.path.join(a.out, "m%d_%d_%s_%s.cmap" % (n, m, kernel, mean)),
                                                         mean, a.env, m, a.budget_ms, kernel, a.repeats)
            print("n=%d: commap %s mean, %s kernel, M=%d: fit %.3f s (median of %d), RMSE %.3f dB" %
                  (n, mean, kernel, m, c_fit, a.repeats, gp_data.rmse(c_mu, truth)), flush=True)
            commap.append(("%d (%s, %s mean)" % (m, kernel, mean), c_fit, gp_data.rmse(c_mu, truth),
                           statistics.fmean(c_sd)))
        s_fit, s_mu, s_sd, s_kernel = sklearn_cached(a.out, n, train, test, a.reuse_sklearn)
        print("n=%d: scikit-learn fit %.1f s, kernel %s" % (n, s_fit, s_kernel), flush=True)
        for m, c_fit, c_rmse, c_std in commap:
            rows.append((n, m, s_fit, c_fit, gp_data.rmse(s_mu, truth), c_rmse, statistics.fmean(s_sd), c_std))
    print()
    print("scikit-learn: exact GP, constant mean, 4-D isotropic RBF; RMSE and std on %d held-out noise-free pairs (%s)" %
          (a.test, a.env))
    print("| readings | commap M (kernel, mean) | sklearn fit (s) | commap fit (s) | speed-up | sklearn RMSE (dB) | commap RMSE (dB) "
          "| RMSE difference | sklearn mean std (dB) | commap mean std (dB) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n, m, sf, cf, sr, cr, ss, cs in rows:
        print("| %d | %s | %.2f | %.3f | %.0fx | %.3f | %.3f | %+.1f %% | %.3f | %.3f |" %
              (n, m, sf, cf, sf / cf, sr, cr, 100.0 * (cr - sr) / sr, ss, cs))


if __name__ == "__main__":
    main()
