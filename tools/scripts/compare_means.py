#!/usr/bin/env python3
"""Which prior mean makes the best communication map? Fits commap-map with the constant,
path-loss and map-aware means on the same simulated readings (commap-world sample) and scores
each on 10000 held-out pairs: RMSE of the predicted mean against the held-out readings, and the
mean predictive standard deviation (latent). The held-out set is drawn with the simulator's
noise switched off (noise_sigma_db=0), so RMSE measures the map, not the test noise.

Usage: python3 tools/scripts/compare_means.py [--build build] [--envs office,cluttered]
       [--sizes 1000,5400] [--out DIR]
"""
import argparse
import os
import statistics

import gp_data


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build")
    ap.add_argument("--envs", default="office,cluttered")
    ap.add_argument("--sizes", default="1000,5400")
    ap.add_argument("--test", type=int, default=10000)
    ap.add_argument("--out", default="out/compare_means")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    print("| env | readings | mean | fit (ms) | RMSE (dB) | mean std (dB) |")
    print("|---|---|---|---|---|---|")
    for env in a.envs.split(","):
        test_csv = os.path.join(a.out, "%s_test.csv" % env)
        test = gp_data.sample(a.build, env, a.test, 1000, test_csv, ["noise_sigma_db=0"])
        truth = [r[4] for r in test]
        for n in [int(s) for s in a.sizes.split(",")]:
            train_csv = os.path.join(a.out, "%s_train_%d.csv" % (env, n))
            gp_data.sample(a.build, env, n, 1, train_csv)
            for mean in ("constant", "pathloss", "map"):
                cmap = os.path.join(a.out, "%s_%d_%s.cmap" % (env, n, mean))
                t, mu, sd = gp_data.fit_and_predict(a.build, train_csv, test_csv, cmap, mean, env)
                print("| %s | %d | %s | %.0f | %.2f | %.2f |" % (env, n, mean, t * 1000, gp_data.rmse(mu, truth),
                                                                 statistics.fmean(sd)), flush=True)


if __name__ == "__main__":
    main()
