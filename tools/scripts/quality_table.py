#!/usr/bin/python3
"""Map quality on the realistic test signal, side by side over environments, in one run.

For each environment: readings from the realistic test signal (commap-world sample --signal
realistic, seed 1) and 10000 test pairs with their noiseless truth (seed 2, --truth-pairs).
Fits with commap-map fit (pinned to core 0 by the caller: taskset -c 0) and scores with
commap-map score: RMSE, mean latent std, cover68/95 and MLPD over the test pairs with a link
(truth >= -93 dBm), the Brier score of P(link both ways) over all of them. The rows:
  map-aware   --env ENV (the default mean: path loss and walls), with the local correction
  no map      --mean pathloss, no --env (what a user without a map gets)
  constant    --mean constant (the seed's prior), with --env only for the bounds
and, with --sklearn, scikit-learn's exact GP with the seed's constant mean and 4-D RBF on the
smallest training set (minutes per fit), scored the same way in Python; with --sklearn-map the
same exact GP on the map-aware mean (path loss and the map's wall count, by least squares:
the issue's "exact GP on a path-loss + walls mean"), from commap-world sample --walls; with
--floor the RMSE of the truth without its shadowing (shadow_sd_db=0 on the same pairs), what a
map that knows every wall's loss but cannot resolve the shadowing scores.
Prints one markdown table. A benchmark, not a test. A bad option, an unknown environment or
--signal key stops it with one line (before any fit); an environment whose map is not here
(willow, grass without ../shared/maps) is skipped with a line.
Usage: taskset -c 0 /usr/bin/python3 tools/scripts/quality_table.py [--build build]
       [--envs office,cluttered,willow,grass] [--sizes 1000,5400] [--sklearn] [--sklearn-map]
       [--rows map-aware,no map,constant] [--signal realistic] [--out DIR]
"""
import argparse
import math
import os
import subprocess
import sys
import time

for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(v, "1")

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gp_data  # noqa: E402

THRESHOLD = -93.0


def score(build, cmap, test_csv):
    out, _ = gp_data.run([os.path.join(build, "commap-map"), "score", cmap, "--data", test_csv])
    m = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 2:
            try:
                m[parts[0]] = float(parts[1])
            except ValueError:
                pass
    return m


def fit(build, train_csv, cmap, mean, env):
    cmd = [os.path.join(build, "commap-map"), "fit", "--data", train_csv, "-o", cmap]
    if mean:
        cmd += ["--mean", mean]
    if env:
        cmd += ["--env", env]
    out, _ = gp_data.run(cmd)
    # "fitted N readings ... in X ms"
    ms = float(out.split(" in ")[1].split(" ms")[0]) if " in " in out else float("nan")
    return ms


def read_truth(path):
    import csv
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return [(float(r["x_src"]), float(r["y_src"]), float(r["x_dst"]), float(r["y_dst"]), float(r["truth_dbm"]))
            for r in rows]


def above(m, v, t):
    s = math.sqrt(max(v, 0.0))
    if s <= 0.0:
        return 1.0 if m >= t else 0.0
    return 0.5 * math.erfc((t - m) / (s * math.sqrt(2.0)))


def read_walls(path):
    import csv
    with open(path) as f:
        return [int(r["walls"]) for r in csv.DictReader(f)]


def map_features(rows, walls):
    """The map-aware mean's features, as estimation/mean_function.hpp: 1, -10 log10 d (d >= 1 m),
    -min(walls, 5)."""
    import numpy as np
    d = np.array([max(math.hypot(r[2] - r[0], r[3] - r[1]), 1.0) for r in rows])
    return np.column_stack([np.ones(len(rows)), -10.0 * np.log10(d), -np.minimum(np.array(walls), 5)])


def sklearn_scores(train_csv, test_csv, walls=None):
    """scikit-learn's exact GP (4-D RBF + white noise, hyperparameters by marginal likelihood) on
    the constant mean (the seed's), or with walls = (train walls, test walls) on the map-aware
    mean: its coefficients by least squares, the GP on the residuals."""
    import numpy as np
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel
    train = gp_data.read_csv(train_csv)
    test = read_truth(test_csv)
    x = np.array([r[:4] for r in train])
    y = np.array([r[4] for r in train])
    xt = np.array([r[:4] for r in test])
    xr = np.array([[r[2], r[3], r[0], r[1]] for r in test])
    t0 = time.perf_counter()
    if walls is None:
        mu = y.mean()
        mean_train = np.full(len(train), mu)
        mean_test = np.full(len(test), mu)
    else:
        h = map_features(train, walls[0])
        beta = np.linalg.lstsq(h, y, rcond=None)[0]
        mean_train = h @ beta
        mean_test = map_features(test, walls[1]) @ beta  # symmetric: d and walls are
    kernel = ConstantKernel(25.0, (1e-3, 1e4)) * RBF(10.0, (0.5, 200.0)) + WhiteKernel(4.0, (1e-3, 1e3))
    gp = GaussianProcessRegressor(kernel=kernel, n_restarts_optimizer=0, normalize_y=False)
    gp.fit(x, y - mean_train)
    fit_ms = 1000.0 * (time.perf_counter() - t0)
    noise = gp.kernel_.k2.noise_level
    m1, s1 = gp.predict(xt, return_std=True)
    m2, s2 = gp.predict(xr, return_std=True)
    v1 = np.maximum(s1 ** 2 - noise, 0.0)
    v2 = np.maximum(s2 ** 2 - noise, 0.0)
    m1 = m1 + mean_test
    m2 = m2 + mean_test
    se = sd = lpd = brier = 0.0
    used = in68 = in95 = 0
    for i, r in enumerate(test):
        t = r[4]
        link = t >= THRESHOLD
        p = above(m1[i], v1[i], THRESHOLD) * above(m2[i], v2[i], THRESHOLD)
        brier += (p - (1.0 if link else 0.0)) ** 2
        if not link:
            continue
        used += 1
        e = m1[i] - t
        s = math.sqrt(v1[i])
        v = max(v1[i], 1e-6)
        se += e * e
        sd += s
        in68 += abs(e) <= s
        in95 += abs(e) <= 1.96 * s
        lpd += -0.5 * math.log(2 * math.pi * v) - 0.5 * e * e / v
    return {"rmse_db": math.sqrt(se / used), "mean_std_db": sd / used, "cover68": in68 / used,
            "cover95": in95 / used, "mlpd": lpd / used, "brier": brier / len(test), "fit_ms": fit_ms,
            "noise_sd": math.sqrt(noise)}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build")
    ap.add_argument("--envs", default="office,cluttered,willow,grass")
    ap.add_argument("--sizes", default="1000,5400")
    ap.add_argument("--signal", default="realistic",
                    help="commap-world's --signal values, comma-separated (realistic,shadow_sd_db=3)")
    ap.add_argument("--sklearn", action="store_true", help="also scikit-learn's exact GP on the smallest size")
    ap.add_argument("--sklearn-map", action="store_true",
                    help="also scikit-learn's exact GP on the map-aware mean (least squares) on the smallest size")
    ap.add_argument("--floor", action="store_true",
                    help="also the RMSE of the truth without its shadowing (every wall's loss known): a floor")
    ap.add_argument("--rows", default="map-aware,no map,constant",
                    help="commap rows to run: map-aware, no map, constant (comma-separated)")
    ap.add_argument("--out", default="out/quality")
    a = ap.parse_args()

    def items(option, value):
        v = [w.strip() for w in value.split(",") if w.strip()]
        if not v:
            ap.error("%s: no value in '%s'" % (option, value))
        return v

    sizes = []
    for w in items("--sizes", a.sizes):
        if not w.isdigit() or int(w) < 1:
            ap.error("--sizes: '%s' is not a positive number of readings" % w)
        sizes.append(int(w))
    known_rows = ("map-aware", "no map", "constant")
    wanted = items("--rows", a.rows)
    for w in wanted:
        if w not in known_rows:
            ap.error("--rows: unknown row '%s' (known: %s)" % (w, ", ".join(known_rows)))
    envs = items("--envs", a.envs)
    # --signal realistic,shadow_sd_db=3: a preset and its refinements, each one --signal.
    sig = [w for v in items("--signal", a.signal) for w in ("--signal", v)]
    for tool in ("commap-world", "commap-map"):
        if not os.access(os.path.join(a.build, tool), os.X_OK):
            ap.error("--build %s: no %s there (make build/%s)" % (a.build, tool, tool))
    try:
        rows = table(a, envs, sizes, wanted, sig)
    except (RuntimeError, OSError) as e:
        sys.exit("quality_table.py: %s" % one_line(e))
    if not rows:
        sys.exit("quality_table.py: no environment gave readings (--envs %s): nothing to tabulate" % a.envs)
    print("| env | readings | model | RMSE (dB) | mean std (dB) | cover68 | cover95 | MLPD | Brier | fit (ms) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for env, n, label, m in rows:
        f = lambda k, d=3: ("%." + str(d) + "f") % m[k] if k in m else "-"  # noqa: E731
        print("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (env, n if n else "any", label, f("rmse_db"), f("mean_std_db"),
              f("cover68"), f("cover95"), f("mlpd"), f("brier", 4), f("fit_ms", 0)))


def one_line(e):
    """A failed tool's message on one line: the tool's own last line of stderr, with its name."""
    text = str(e).strip().splitlines()
    if isinstance(e, RuntimeError) and len(text) > 1:
        tool = os.path.basename(text[0].split(" ")[0])
        msg = [l for l in text[1:] if l.strip() and not l.startswith("Run with --help")]
        return "%s %s failed: %s" % (tool, text[0].split(" ")[1] if " " in text[0] else "", msg[-1] if msg else "no message")
    return text[-1] if text else repr(e)


def table(a, envs, sizes, wanted, sig):
    os.makedirs(a.out, exist_ok=True)
    world = os.path.join(a.build, "commap-world")
    rows = []
    # Every environment's test pairs first: a bad environment or signal fails before any fit.
    tests = []
    for env in envs:
        test = os.path.join(a.out, "%s-test.csv" % env)
        try:
            gp_data.run([world, "sample", "--env", env, *sig, "--pairs", "10000", "--seed", "2",
                         "--truth-pairs", "-o", test])
        except RuntimeError as e:
            # Exit 2 is a usage error (an unknown environment, a bad --signal): the same for
            # every run, so stop; exit 1 a map that cannot be read here (willow, grass without
            # ../shared/maps): skip that environment.
            if " failed (2):" in str(e).splitlines()[0]:
                raise
            print("%s: skipped (%s)" % (env, str(e).strip().splitlines()[-1]), file=sys.stderr)
            continue
        tests.append((env, test))
    for env, test in tests:
        if a.floor:
            # The same test pairs without the shadowing: the truth's path loss and every wall's
            # own loss, known exactly. A map that cannot resolve the shadowing (no readings near
            # a pair) scores this at best.
            flat = os.path.join(a.out, "%s-test-noshadow.csv" % env)
            gp_data.run([world, "sample", "--env", env, *sig, "--signal", "shadow_sd_db=0", "--pairs", "10000",
                         "--seed", "2", "--truth-pairs", "-o", flat])
            se = used = 0
            for t, u in zip(read_truth(test), read_truth(flat)):
                if t[4] >= THRESHOLD:
                    se += (t[4] - u[4]) ** 2
                    used += 1
            rows.append((env, 0, "floor: the truth without its shadowing", {"rmse_db": math.sqrt(se / used)} if used else {}))
        for n in sizes:
            train = os.path.join(a.out, "%s-%d.csv" % (env, n))
            gp_data.run([world, "sample", "--env", env, *sig, "--pairs", str(n), "--seed", "1",
                         "-o", train])
            for row, label, mean, env_arg in (("map-aware", "map-aware", None, env),
                                              ("no map", "no map (path loss)", "pathloss", None),
                                              ("constant", "constant", "constant", env)):
                if row not in wanted:
                    continue
                cmap = os.path.join(a.out, "%s-%d-%s.cmap" % (env, n, mean or "map"))
                ms = fit(a.build, train, cmap, mean, env_arg)
                m = score(a.build, cmap, test)
                m["fit_ms"] = ms
                rows.append((env, n, "commap, " + label, m))
                print("%s %d %s: RMSE %.3f cover95 %.3f" % (env, n, label, m.get("rmse_db", float("nan")),
                                                            m.get("cover95", float("nan"))), file=sys.stderr, flush=True)
            if a.sklearn and n == min(sizes):
                m = sklearn_scores(train, test)
                rows.append((env, n, "scikit-learn exact GP, constant mean", m))
                print("%s %d sklearn: RMSE %.3f cover95 %.3f (%.0f ms)" % (env, n, m["rmse_db"], m["cover95"],
                                                                         m["fit_ms"]), file=sys.stderr, flush=True)
            if a.sklearn_map and n == min(sizes):
                # The same readings and pairs again, with the map's wall count of each (same seeds).
                train_w = os.path.join(a.out, "%s-%d-walls.csv" % (env, n))
                test_w = os.path.join(a.out, "%s-test-walls.csv" % env)
                gp_data.run([world, "sample", "--env", env, *sig, "--pairs", str(n), "--seed", "1",
                             "--walls", "-o", train_w])
                gp_data.run([world, "sample", "--env", env, *sig, "--pairs", "10000", "--seed", "2",
                             "--truth-pairs", "--walls", "-o", test_w])
                m = sklearn_scores(train, test, (read_walls(train_w), read_walls(test_w)))
                rows.append((env, n, "scikit-learn exact GP, path loss + walls mean", m))
                print("%s %d sklearn map: RMSE %.3f cover95 %.3f (%.0f ms)" % (env, n, m["rmse_db"], m["cover95"],
                                                                             m["fit_ms"]), file=sys.stderr, flush=True)
    return rows


if __name__ == "__main__":
    main()
