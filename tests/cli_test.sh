#!/usr/bin/env bash
# CLI checks run by CTest: bad scenarios fail with exit code 2 and one line naming the file
# and key; good commands succeed. Usage: cli_test.sh MYXO_BINARY SCRATCH_DIR
set -u
myxo=$1
dir=$2
rm -rf "$dir" && mkdir -p "$dir"
fails=0
expect() {  # expect CODE PATTERN -- command...
  local code=$1 pattern=$2; shift 3
  local out rc
  out=$("$@" 2>&1); rc=$?
  if [ "$rc" -ne "$code" ] || ! grep -q -- "$pattern" <<<"$out"; then
    echo "FAIL: $* -> exit $rc (want $code), output: $out"; fails=$((fails + 1))
  else
    echo "ok: $* -> exit $rc"
  fi
}
printf '[cell]\nspeed = -1\n' > "$dir/range.toml"
printf '[cell]\nsped = 4\n' > "$dir/unknown.toml"
printf '[cell]\nspeed = "fast"\n' > "$dir/type.toml"
printf '[cell\nspeed = 4\n' > "$dir/syntax.toml"
expect 2 "range.toml: cell.speed: -1 is out of range" -- "$myxo" run "$dir/range.toml" --out "$dir/o"
expect 2 "unknown.toml: cell.sped: unknown key" -- "$myxo" run "$dir/unknown.toml" --out "$dir/o"
expect 2 "type.toml: cell.speed" -- "$myxo" movie "$dir/type.toml" --out "$dir/o.mp4"
expect 2 "syntax.toml:1:" -- "$myxo" run "$dir/syntax.toml" --out "$dir/o"
expect 2 "cell.speed" -- "$myxo" run demo --set cell.speed=0 --out "$dir/o"
expect 2 "colouring" -- "$myxo" movie demo --colouring rainbow --out "$dir/o.mp4"
expect 0 "B = 5.956e-22" -- "$myxo" calibrate-bending --ka 1e-15
expect 0 "movie-2.10" -- "$myxo" list
expect 0 "wrote" -- "$myxo" movie demo --set output.duration=0.2 --set init.cells=8 --out "$dir/tiny.mp4"
expect 0 "wrote" -- "$myxo" run demo --set output.duration=0.2 --set init.cells=8 --out "$dir/run"
expect 0 "wrote" -- "$myxo" render "$dir/run/trajectory.h5" --colouring cluster --frame 0.2 --out "$dir/still.png"
[ -s "$dir/tiny.mp4" ] && [ -s "$dir/still.png" ] && [ -s "$dir/run/summary.json" ] || { echo "FAIL: outputs missing"; fails=$((fails + 1)); }
# A run that becomes unstable (20 free rods, k^c = 10 N/m: the step collapses below the 1e-3 s floor at the
# first contact, t ~ 1.9 s): exit 1 with one line naming time, cell and term; summary "failed" with the
# message; the trajectory keeps its frames and `myxo analyze` reads it.
unstable=(run demo --threads 1 --set init.cells=20 --set cell.particles=2 --set cell.k_angular=1e-15
          --set cell.k_linear=1e-5 --set cell.k_contact=10 --set solver.min_step=1e-3
          --set output.frame_interval=0.01 --set output.duration=1 --out "$dir/unstable")
expect 1 "^myxo: error: unstable at t = .* s: cell .*step collapsed.*largest force on it: " -- "$myxo" "${unstable[@]}"
[ "$("$myxo" "${unstable[@]}" 2>&1 | wc -l)" -eq 1 ] &&
  grep -q '"status": "failed"' "$dir/unstable/summary.json" && grep -q '"error": "unstable at t = ' "$dir/unstable/summary.json" ||
  { echo "FAIL: unstable run: not one line, or summary not \"failed\" with the error"; fails=$((fails + 1)); }
expect 0 "frames analysed" -- "$myxo" analyze "$dir/unstable/trajectory.h5" --no-plots --out "$dir/unstable/analysis"
# A sweep with one such run finishes the other and exits 1, saying how many failed.
printf 'scenario = "demo"\nseeds = [1]\nparallel = 1\nset = ["output.duration=0.05", "output.frame_interval=0.01", "init.cells=20", "cell.particles=2", "cell.k_angular=1e-15", "cell.k_linear=1e-5", "solver.min_step=1e-3"]\n[axes]\n"cell.k_contact" = [6e-4, 10.0]\n' > "$dir/sweep.toml"
expect 1 "2 runs, 1 failed" -- "$myxo" sweep "$dir/sweep.toml" --out "$dir/sweep"
# myxo precision: a shipped scene by its subfolder name, shortened; bad options exit 2.
prec=(precision precision/flailing-rear --set output.duration=0.05 --set output.frame_interval=0.01 --horizon 1
      --integrators dopri5,rosenbrock --atols 2.5e-9 --reference-atol 2.5e-11)
expect 0 "wrote" -- "$myxo" "${prec[@]}" --out "$dir/prec"
[ -s "$dir/prec/precision.csv" ] && [ -s "$dir/prec/precision_runs.csv" ] && [ -s "$dir/prec/precision.png" ] &&
  head -1 "$dir/prec/precision.csv" | grep -q "wall_s,cpu_s" && [ "$(wc -l < "$dir/prec/precision.csv")" -eq 4 ] ||
  { echo "FAIL: precision outputs missing"; fails=$((fails + 1)); }
expect 2 "euler" -- "$myxo" "${prec[@]}" --integrators euler --out "$dir/prec-bad"
expect 2 "horizon" -- "$myxo" "${prec[@]}" --horizon 100 --out "$dir/prec-bad"
expect 2 "atols" -- "$myxo" "${prec[@]}" --atols -1 --out "$dir/prec-bad"
expect 2 "seeds" -- "$myxo" "${prec[@]}" --seeds 0 --out "$dir/prec-bad"
expect 2 "cannot open" -- "$myxo" precision precision/none --out "$dir/prec-bad"
expect 2 "give a scenario" -- "$myxo" precision --out "$dir/prec-bad"
rm -f "$dir/prec/precision.png"
expect 0 "wrote" -- "$myxo" precision --replot "$dir/prec"
[ -s "$dir/prec/precision.png" ] || { echo "FAIL: replot wrote no PNG"; fails=$((fails + 1)); }
echo "cli: $((23 - fails)) passed, $fails failed"
[ "$fails" -eq 0 ]
