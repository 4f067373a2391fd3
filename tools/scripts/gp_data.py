"""Shared helpers of the communication-map comparison scripts: simulated readings from
commap-world, commap-map fit/predict, and error metrics. Pure Python (no numpy needed)."""
import csv
import math
import os
import subprocess
import time


def run(cmd):
    """Runs a command, returns (stdout, seconds); raises with its stderr on failure."""
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if p.returncode != 0:
        raise RuntimeError("%s failed (%d):\n%s" % (" ".join(cmd), p.returncode, p.stderr))
    return p.stdout, dt


def sample(build, env, n, seed, out, extra=()):
    """Simulated readings (x_src,y_src,x_dst,y_dst,rssi_dbm) via commap-world sample."""
    cmd = [os.path.join(build, "commap-world"), "sample", "--env", env, "--pairs", str(n),
           "--seed", str(seed), "--robots", "6", "-o", out]
    for s in extra:
        cmd += ["--signal", s]
    run(cmd)
    return read_csv(out)


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return [(float(r["x_src"]), float(r["y_src"]), float(r["x_dst"]), float(r["y_dst"]),
             float(r["rssi_dbm"])) for r in rows]


def write_csv(path, rows):
    with open(path, "w") as f:
        f.write("x_src,y_src,x_dst,y_dst,rssi_dbm\n")
        for r in rows:
            f.write("%.3f,%.3f,%.3f,%.3f,%.2f\n" % r)


def fit_and_predict(build, train_csv, test_csv, cmap, mean, env, inducing=128, budget_ms=10000, kernel=None,
                    repeats=1):
    """commap-map fit then predict; returns (fit seconds as reported by the tool, the median of
    `repeats` identical fits, means, stds). kernel None: the tool's default."""
    cmd = [os.path.join(build, "commap-map"), "fit", "--data", train_csv, "--mean", mean,
           "--inducing", str(inducing), "--budget-ms", str(budget_ms), "-o", cmap]
    if kernel:
        cmd += ["--kernel", kernel]
    if env:
        cmd += ["--env", env]
    times = []
    for _ in range(max(1, repeats)):
        out, _ = run(cmd)
        times.append(float(out.split(" in ")[1].split(" ms")[0]))
    times.sort()
    fit_ms = times[len(times) // 2]
    pred, _ = run([os.path.join(build, "commap-map"), "predict", cmap, "--pairs", test_csv] +
                  (["--env", env] if env else []))
    lines = pred.strip().split("\n")[1:]
    means = [float(l.split(",")[0]) for l in lines]
    stds = [float(l.split(",")[1]) for l in lines]
    return fit_ms / 1000.0, means, stds


def rmse(pred, truth):
    return math.sqrt(sum((p - t) ** 2 for p, t in zip(pred, truth)) / len(truth))
