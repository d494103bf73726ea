#!/usr/bin/env bash
# Scaling series of issue 12 (run on demand, not a test): Movie 2.6's scene (Chapter 2 density,
# 5e6 cm^-2, periodic, rosenbrock as shipped) at several population sizes, for a short simulated
# time each from its random start. Prints per size: steps (accepted + rejected), wall, ns per
# particle per step and per rhs evaluation, peak RSS, bytes per particle (whole RSS, and marginal:
# the RSS above the first size's over the particles above its), and the cost per particle per step
# as a ratio to the first size's. The first simulated minute includes the random start's
# transient at every size alike (same density and start rule).
#
# Usage: [MYXO=build/cli/myxo] [THREADS=2] [MINUTES=1] [CELLS="500 5000 50000 100000"] bench/scaling.sh
# Peak RSS is the whole process's (population, integrator, trajectory output).
set -euo pipefail
MYXO=${MYXO:-build/cli/myxo}
THREADS=${THREADS:-2}
MINUTES=${MINUTES:-1}
CELLS=${CELLS:-"500 5000 50000 100000"}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
printf '%8s %9s %7s %9s %10s %10s %8s %8s %8s %6s\n' cells particles steps wall_s ns/p/step ns/p/rhs rss_MB bytes/p marginal ratio
for n in $CELLS; do
  /usr/bin/time -f "%M" -o "$out/rss" "$MYXO" run movie-2.6 --set init.cells="$n" --set output.duration="$MINUTES" \
    --set output.frame_interval="$MINUTES" --threads "$THREADS" --no-velocity --out "$out/run" --overwrite >/dev/null
  python3 - "$out/run/summary.json" "$out/rss" "$out/first" "$n" <<'PY'
import json, os, sys
s = json.load(open(sys.argv[1]))
rss_kb = float(open(sys.argv[2]).read().split()[-1])
cells = int(sys.argv[4])
p = cells * s["parameters"]["cell"]["N"]
c = s["counts"]
steps = c["accepted_steps"] + c["rejected_steps"]
wall = s["timing"]["wall_s"]
per_step = wall / steps / p * 1e9
per_rhs = wall / c["rhs_evaluations"] / p * 1e9
if not os.path.exists(sys.argv[3]):
    open(sys.argv[3], "w").write(f"{per_step} {rss_kb} {p}")
first, rss0, p0 = (float(x) for x in open(sys.argv[3]).read().split())
marginal = f"{(rss_kb - rss0) * 1024 / (p - p0):8.0f}" if p > p0 else f"{'-':>8}"
print(f"{cells:8d} {p:9d} {steps:7d} {wall:9.2f} {per_step:10.1f} {per_rhs:10.1f} {rss_kb / 1024:8.1f} "
      f"{rss_kb * 1024 / p:8.0f} {marginal} {per_step / first:6.2f}")
PY
done
