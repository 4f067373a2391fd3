#!/bin/sh
# PM against RAND as in the seed's Fig. 3: final RMSE, mean std and distance per robot after a
# mission, for team sizes, environments and seeds; one line per run, then the means per setting.
#   tools/scripts/pm_vs_rand.sh [OUT_DIR] [MINUTES] [SEEDS] [ROBOTS] [ENVS]
# Defaults: out/pm-vs-rand, 30 minutes, seeds "1 2 3", robots "2 4 6", envs "office cluttered".
# SIM_FLAGS adds flags to every run (e.g. SIM_FLAGS="--mean constant": the seed's constant-mean GP
# for the merged map). Needs build/commap-sim (make). Prints CSV: env,robots,strategy,seed,rmse_db,mean_std_db,
# readings,distance_m,wall_s
set -eu
out=${1:-out/pm-vs-rand}
minutes=${2:-30}
seeds=${3:-"1 2 3"}
robots=${4:-"2 4 6"}
envs=${5:-"office cluttered"}
sim=${SIM:-build/commap-sim}
SIM_FLAGS=${SIM_FLAGS:-}  # e.g. "--mean constant", the seed's GP
[ -x "$sim" ] || { echo "pm_vs_rand: $sim is not built (make)" >&2; exit 1; }
mkdir -p "$out"
runs="$out/runs.csv"
echo "env,robots,strategy,seed,rmse_db,mean_std_db,readings,distance_m,wall_s" > "$runs.tmp"
for env in $envs; do for n in $robots; do for strategy in pm rand; do for seed in $seeds; do
  dir="$out/$env-$n-$strategy-$seed"
  "$sim" --env "$env" --robots "$n" --strategy "$strategy" --minutes "$minutes" --seed "$seed" $SIM_FLAGS \
         --out "$dir" --quiet
  python3 - "$dir/summary.json" "$env" "$n" "$strategy" "$seed" >> "$runs.tmp" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
f = d["final"]
print(f"{sys.argv[2]},{sys.argv[3]},{sys.argv[4]},{sys.argv[5]},{f['rmse_db']:.4f},{f['mean_std_db']:.4f},"
      f"{f['readings']},{f['distance_m']:.1f},{d['wall_s']:.2f}")
PY
  tail -n 1 "$runs.tmp"
done; done; done; done
mv "$runs.tmp" "$runs"
echo "means per setting (over seeds):"
python3 - "$runs" <<'PY'
import csv, sys, collections
rows = list(csv.DictReader(open(sys.argv[1])))
g = collections.OrderedDict()
for r in rows:
    g.setdefault((r["env"], r["robots"], r["strategy"]), []).append(r)
print("env,robots,strategy,runs,rmse_db,mean_std_db,readings,distance_m,wall_s")
for (e, n, s), rs in g.items():
    m = lambda k: sum(float(x[k]) for x in rs) / len(rs)
    print(f"{e},{n},{s},{len(rs)},{m('rmse_db'):.4f},{m('mean_std_db'):.4f},{m('readings'):.0f},{m('distance_m'):.1f},{m('wall_s'):.2f}")
PY
