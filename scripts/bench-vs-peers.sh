#!/usr/bin/env bash
# Times wheatdem against LIGGGHTS-PUBLIC, LAMMPS and Yade on the settle benchmark, side by side
# on this machine, from the very bed the peers are timed on:
#   scripts/bench-vs-peers.sh [RUNS] [SHARED_DIR]      (defaults: 3 runs, ../shared)
# Prints one line per run and then the median of each code at 1 and 2 ranks/threads.
# Needs the peers' inputs in SHARED_DIR/bench/peers (they install themselves from Debian).
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-3}
shared=${2:-../shared}
peers="$shared/bench/peers/run.sh"
[ -x build/wheatdem ] || bash scripts/build.sh
[ -f "$peers" ] || { echo "no $peers" >&2; exit 2; }
out=$(mktemp)
for np in 1 2; do
  for ((k = 0; k < runs; ++k)); do
    pss=$(build/wheatdem bench settle --threads "$np" --from "$shared/bench/p1_settled.txt" | sed -n 's/^sphere_steps_per_s=//p')
    echo "settle wheatdem ranks=$np sphere_steps_per_s=$pss" | tee -a "$out"
    bash "$peers" settle "$np" | tee -a "$out"
  done
done
echo "medians (sphere-steps per second):"
python3 - "$out" <<'PY'
import sys, statistics, collections
runs = collections.defaultdict(list)
for line in open(sys.argv[1]):
    f = dict(w.split("=", 1) for w in line.split()[2:] if "=" in w)
    try:
        runs[(line.split()[1], f["ranks"])].append(float(f["sphere_steps_per_s"]))
    except (KeyError, ValueError):
        pass
for (code, ranks), v in sorted(runs.items()):
    print(f"  {code:10s} ranks={ranks}  {statistics.median(v):.3g}  ({len(v)} runs)")
PY
rm -f "$out"
