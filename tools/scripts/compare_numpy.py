#!/usr/bin/python3
"""The figures of estimation/README.md that need a GP outside commap: on `make compare`'s data
(its cached readings, held-out pairs and scikit-learn fit), at scikit-learn's fitted
hyperparameters (s2, lengthscale, noise), with the constant mean (the training readings' mean):
  - the exact GP with the isotropic kernel (a check: it should score scikit-learn's RMSE) and
    with the reciprocal kernel k_r(x, x') = (k(x, x') + k(x, swap x')) / 2;
  - the sparse VFE posterior (sparse-gp.md's stable form) with the isotropic kernel at
    M = 128 and 256 k-means inducing pairs, and at M = 128 greedy maximum-variance pairs (a
    pivoted Cholesky of K_ff) and a random subset of the readings: how much the choice of
    inducing pairs matters with the hyperparameters held fixed.
RMSE of the mean against the noise-free truth, in dB. Needs numpy and scikit-learn (KMeans),
which `make compare` installs. A benchmark of the method, not of commap's code.
Usage: taskset -c 0 /usr/bin/python3 tools/scripts/compare_numpy.py [--out out/compare_sklearn]
"""
import argparse
import json
import os
import re
import sys

for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(v, "1")

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gp_data  # noqa: E402

import numpy as np  # noqa: E402

JITTER = 1e-6  # of the prior variance on K_uu's diagonal, as commap's default


def hyperparameters(cache):
    """(s2, lengthscale, sn2) of scikit-learn's fit: exact if the cache has theta (written by
    compare_sklearn.py since the split), else parsed from the kernel's 3-digit string."""
    if "theta" in cache:
        return tuple(cache["theta"])
    m = re.match(r"\s*([\d.e+-]+)\*\*2 \* RBF\(length_scale=([\d.e+-]+)\) \+ WhiteKernel\(noise_level=([\d.e+-]+)\)",
                 cache["kernel"])
    if not m:
        raise SystemExit("cannot read the kernel %r" % cache["kernel"])
    return float(m.group(1)) ** 2, float(m.group(2)), float(m.group(3))


def swap(x):
    return x[:, [2, 3, 0, 1]]


def rbf(a, b, ls):
    d2 = ((a[:, None, :] - b[None, :, :]) / ls) ** 2
    return np.exp(-0.5 * d2.sum(axis=2))


def kernel(a, b, s2, ls, reciprocal):
    k = rbf(a, b, ls)
    if reciprocal:
        k = 0.5 * (k + rbf(a, swap(b), ls))
    return s2 * k


def in_chunks(f, xt, size=1000):
    return np.concatenate([f(xt[i:i + size]) for i in range(0, len(xt), size)])


def exact_mean(x, r, xt, s2, ls, sn2, reciprocal):
    kff = kernel(x, x, s2, ls, reciprocal) + sn2 * np.eye(len(x))
    alpha = np.linalg.solve(kff, r)
    return in_chunks(lambda q: kernel(q, x, s2, ls, reciprocal) @ alpha, xt)


def vfe_mean(x, r, xt, z, s2, ls, sn2):
    """sparse-gp.md: L = chol(K_uu), A = L^-1 K_uf / sn, B = I + AA', c = L_B^-1 A r / sn,
    mean = k_u*' L^-T L_B^-T c."""
    kuu = kernel(z, z, s2, ls, False) + JITTER * s2 * np.eye(len(z))
    l = np.linalg.cholesky(kuu)
    a = np.linalg.solve(l, kernel(z, x, s2, ls, False)) / np.sqrt(sn2)
    lb = np.linalg.cholesky(np.eye(len(z)) + a @ a.T)
    c = np.linalg.solve(lb, a @ r) / np.sqrt(sn2)
    w = np.linalg.solve(l.T, np.linalg.solve(lb.T, c))
    return in_chunks(lambda q: kernel(q, z, s2, ls, False) @ w, xt)


def kmeans_pairs(x, m, ls):
    from sklearn.cluster import KMeans
    km = KMeans(n_clusters=m, n_init=1, random_state=0).fit(x / ls)
    return km.cluster_centers_ * ls


def greedy_pairs(x, m, s2, ls):
    """Greedy maximum posterior variance: each next pair is the reading whose variance given the
    pairs so far is largest (pivoted Cholesky of K_ff, O(n m^2))."""
    n = len(x)
    var = np.full(n, s2)
    rows = np.zeros((m, n))
    picked = []
    for j in range(m):
        p = int(np.argmax(var))
        picked.append(p)
        row = (kernel(x[p:p + 1], x, s2, ls, False)[0] - rows[:j, p] @ rows[:j]) / np.sqrt(var[p])
        rows[j] = row
        var = np.maximum(var - row ** 2, 0.0)
        var[picked] = -1.0
    return x[picked]


def random_pairs(x, m):
    return x[np.random.default_rng(0).choice(len(x), size=m, replace=False)]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="out/compare_sklearn", help="make compare's output directory")
    ap.add_argument("--sizes", default="1000,2000")
    a = ap.parse_args()
    test = np.array(gp_data.read_csv(os.path.join(a.out, "test.csv")))
    xt, truth = test[:, :4], test[:, 4]
    rows = []
    for n in [int(s) for s in a.sizes.split(",")]:
        cache_path = os.path.join(a.out, "sklearn_%d.json" % n)
        if not os.path.exists(cache_path):
            raise SystemExit("%s missing: run `make compare` first" % cache_path)
        with open(cache_path) as f:
            cache = json.load(f)
        s2, ls, sn2 = hyperparameters(cache)
        train = np.array(gp_data.read_csv(os.path.join(a.out, "train_%d.csv" % n)))
        x, y = train[:, :4], train[:, 4]
        mu = y.mean()
        r = y - mu

        def score(mean):
            return float(np.sqrt(np.mean((mu + mean - truth) ** 2)))

        sk = float(np.sqrt(np.mean((np.array(cache["mean"]) - truth) ** 2)))
        print("n=%d: s2 %.3f, lengthscale %.3f, sn2 %.3f; scikit-learn's own RMSE %.3f dB" % (n, s2, ls, sn2, sk),
              flush=True)
        rows.append((n, "exact", "isotropic", "-", score(exact_mean(x, r, xt, s2, ls, sn2, False))))
        rows.append((n, "exact", "reciprocal", "-", score(exact_mean(x, r, xt, s2, ls, sn2, True))))
        for m in (128, 256):
            rows.append((n, "sparse M = %d" % m, "isotropic", "k-means",
                         score(vfe_mean(x, r, xt, kmeans_pairs(x, m, ls), s2, ls, sn2))))
        rows.append((n, "sparse M = 128", "isotropic", "greedy max. variance",
                     score(vfe_mean(x, r, xt, greedy_pairs(x, 128, s2, ls), s2, ls, sn2))))
        rows.append((n, "sparse M = 128", "isotropic", "random readings",
                     score(vfe_mean(x, r, xt, random_pairs(x, 128), s2, ls, sn2))))
        for row in rows[-6:]:
            print("  %s, %s, %s: RMSE %.3f dB" % row[1:], flush=True)
    print()
    print("At scikit-learn's hyperparameters, constant mean; RMSE on %d held-out noise-free pairs" % len(truth))
    print("| readings | GP | kernel | inducing pairs | RMSE (dB) |")
    print("|---|---|---|---|---|")
    for row in rows:
        print("| %d | %s | %s | %s | %.3f |" % row)


if __name__ == "__main__":
    main()
