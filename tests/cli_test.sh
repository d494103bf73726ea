#!/usr/bin/env bash
# CLI checks run by CTest: bad scenarios fail with exit code 2 and one line naming the file
# and key; good commands succeed. Usage: cli_test.sh MYXO_BINARY SCRATCH_DIR
set -u
myxo=$1
dir=$2
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$dir" && mkdir -p "$dir"
fails=0 checks=0
expect() {  # expect CODE PATTERN -- command...
  local code=$1 pattern=$2; shift 3
  local out rc
  checks=$((checks + 1))
  out=$("$@" 2>&1); rc=$?
  if [ "$rc" -ne "$code" ] || ! grep -q -- "$pattern" <<<"$out"; then
    echo "FAIL: $* -> exit $rc (want $code), output: ${out:0:400}"; fails=$((fails + 1))
  else
    echo "ok: $* -> exit $rc"
  fi
}
expect_line() {  # expect_line CODE PATTERN -- command...: also exactly one line of output
  local code=$1 pattern=$2; shift 3
  local out rc
  checks=$((checks + 1))
  out=$(timeout -k 2 "${MYXO_CLI_TIMEOUT:-60}" "$@" 2>&1); rc=$?
  if [ "$rc" -ne "$code" ] || ! grep -q -- "$pattern" <<<"$out" || [ "$(wc -l <<<"$out")" -ne 1 ] || [ "${#out}" -gt 600 ]; then
    echo "FAIL: $* -> exit $rc (want $code, one line), output: ${out:0:400}"; fails=$((fails + 1))
  else
    echo "ok: $* -> exit $rc, one line"
  fi
}
check() {  # check DESCRIPTION -- command...: the command succeeds
  local what=$1; shift 2
  checks=$((checks + 1))
  if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; fails=$((fails + 1)); fi
}
# The encoders load with the first image or movie (render/src/codec.hpp), not with every process:
# with them linked, each myxo command spent 0.25 s loading ~180 libraries before main.
check "myxo links no image or video codec library" -- bash -c "! ldd '$myxo' | grep -q -E 'opencv_(videoio|imgcodecs)'"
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
# A copy of myxo beside a module that does not load falls back to the build's own.
mkdir -p "$dir/copy" && cp "$myxo" "$dir/copy/myxo" && echo "not a library" > "$dir/copy/libmyxo_codec.so"
expect 0 "wrote" -- "$dir/copy/myxo" render "$dir/run/trajectory.h5" --frame 0.2 --out "$dir/copy/still.png"
[ -s "$dir/tiny.mp4" ] && [ -s "$dir/still.png" ] && [ -s "$dir/run/summary.json" ] || { echo "FAIL: outputs missing"; fails=$((fails + 1)); }
# A run that becomes unstable (20 free rods, k^c = 10 N/m: the step collapses below the 1e-3 s floor at the
# first contact, t ~ 1.9 s): exit 1 with one line naming time, cell and term; summary "failed" with the
# message; the trajectory keeps its frames and `myxo analyze` reads it.
unstable=(run demo --threads 1 --set init.cells=20 --set cell.particles=2 --set cell.k_angular=1e-15
          --set cell.k_linear=1e-5 --set cell.k_contact=10 --set solver.min_step=1e-3
          --set output.frame_interval=0.01 --set output.duration=1 --out "$dir/unstable")
expect 1 "^myxo: error: unstable at t = .* s: cell .*step collapsed.*largest force on it: " -- "$myxo" "${unstable[@]}"
[ "$("$myxo" "${unstable[@]}" --overwrite 2>&1 | wc -l)" -eq 1 ] &&
  grep -q '"status": "failed"' "$dir/unstable/summary.json" && grep -q '"error": "unstable at t = ' "$dir/unstable/summary.json" ||
  { echo "FAIL: unstable run: not one line, or summary not \"failed\" with the error"; fails=$((fails + 1)); }
expect 0 "frames analysed" -- "$myxo" analyze "$dir/unstable/trajectory.h5" --no-plots --out "$dir/unstable/analysis"
# A sweep with one such run finishes the other and exits 1, saying how many failed.
printf 'scenario = "demo"\nseeds = [1]\nparallel = 1\nset = ["output.duration=0.05", "output.frame_interval=0.01", "init.cells=20", "cell.particles=2", "cell.k_angular=1e-15", "cell.k_linear=1e-5", "solver.min_step=1e-3"]\n[axes]\n"cell.k_contact" = [6e-4, 10.0]\n' > "$dir/sweep.toml"
expect 1 "2 runs, 1 failed" -- "$myxo" sweep "$dir/sweep.toml" --out "$dir/sweep"
# Sweeps on Slurm (issue 17): a task runs one run; --collect gathers, exit 1 naming unfinished runs;
# --slurm writes the job array (here of a shipped sweep by name) and runs nothing.
expect 1 "2 runs: 0 complete, 0 failed, 2 not finished" -- "$myxo" sweep "$dir/sweep.toml" --out "$dir/sweep-array" --collect
expect 0 "task 0: .*k_contact=0.0006_seed=1: complete" -- "$myxo" sweep "$dir/sweep.toml" --out "$dir/sweep-array" --task 0
expect 1 "not finished: .*k_contact=1e+01_seed=1: not started" -- "$myxo" sweep "$dir/sweep.toml" --out "$dir/sweep-array" --collect
expect 1 "2 runs: 1 complete, 1 failed, 0 not finished" -- "$myxo" sweep "$dir/sweep.toml" --out "$dir/sweep" --collect
expect_line 2 "task: 2 is out of range; allowed: 0 to 1" -- "$myxo" sweep "$dir/sweep.toml" --out "$dir/sweep-array" --task 2
expect 0 "sweep.sbatch: 8 array tasks, each --cpus-per-task=1 --mem=320M --time=0-00:13:00" -- "$myxo" sweep fig-2.6-small --out "$dir/slurm" --slurm
check "the script runs task i of the shipped spec" -- grep -q "sweep '.*/sweeps/fig-2.6-small.toml' --out '$dir/slurm' --task \"\$SLURM_ARRAY_TASK_ID\"" "$dir/slurm/sweep.sbatch"
check "--slurm ran nothing" -- test ! -e "$dir/slurm/table.csv"
expect_line 2 "time: '12h' is not a Slurm time limit; allowed: M, M:S" -- "$myxo" sweep fig-2.6-small --out "$dir/slurm" --slurm --time 12h
expect_line 2 "submit requires --slurm" -- "$myxo" sweep fig-2.6-small --out "$dir/slurm" --submit
expect_line 2 "no-such-sweep: no such spec file or shipped sweep; allowed: a spec file or .*fig-2.6-small" -- "$myxo" sweep no-such-sweep
expect 0 "^fig-2.6-small .*Fig 2.6" -- "$myxo" list
expect 0 "produce.sbatch: 2 array tasks, each --cpus-per-task=1 --mem=576M --time=0-00:10:00" -- "$myxo" produce 'movie-2.[12]' --out "$dir/prod-slurm" --duration 0.2 --slurm
expect_line 2 "submit requires --slurm" -- "$myxo" produce movie-2.1 --out "$dir/prod-slurm" --submit
expect 0 "^precision/collision " -- "$myxo" list
expect 0 "^fig-2.A.1 .*Fig 2.A.1" -- "$myxo" list
expect 0 "flailing (thesis 2.A.1): leading particle s_l = .* s_t/s_l = " -- "$myxo" analyze "$dir/run/trajectory.h5" --no-plots --out "$dir/run/analysis"
check "analyze writes flailing.json" -- grep -q '"s_trail_over_s_lead"' "$dir/run/analysis/flailing.json"
printf 'scenario = "demo"\nplot = "alignment"\n[axes]\n"cell.bending" = [1e-23]\n' > "$dir/badplot.toml"
expect_line 2 "badplot.toml: plot: .alignment. is not allowed; allowed: final_alignment, flailing_ratio" -- "$myxo" sweep "$dir/badplot.toml" --out "$dir/badplot"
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

# ---- Reliability (issue 15)
# Malformed scenarios (tests/data/bad): exit 2 with one line naming the file.
for f in "$here"/data/bad/*.toml; do
  expect_line 2 "$(basename "$f")" -- "$myxo" run "$f" --out "$dir/bad-out"
done
[ ! -e "$dir/bad-out/trajectory.h5" ] || { echo "FAIL: a bad scenario wrote a trajectory"; fails=$((fails + 1)); }
# Not a regular file: a directory, devices, a FIFO (would block forever), an endless device.
mkfifo "$dir/fifo.toml"
for f in "$dir" /dev/null /dev/zero /dev/urandom "$dir/fifo.toml"; do
  expect_line 2 "$f: .*\(directory\|not a regular file\)" -- "$myxo" run "$f" --out "$dir/bad-out"
done
# init.file: the same checks (a FIFO, /dev/zero), and CSV problems.
printf '[init]\nkind = "csv"\nfile = "fifo.toml"\n[cell]\nparticles = 2\n' > "$dir/init-fifo.toml"
expect_line 2 "fifo.toml: is not a regular file" -- "$myxo" run "$dir/init-fifo.toml" --out "$dir/bad-out"
csv_scen() {  # csv_scen NAME CSVTEXT: a scenario NAME.toml starting from NAME.csv (2 cells of 3 particles)
  printf '%b' "$2" > "$dir/$1.csv"
  printf '[init]\nkind = "csv"\nfile = "%s.csv"\ncells = 2\n[cell]\nparticles = 3\n[domain]\nside = 20\n[output]\nduration = 0.05\nframe_interval = 0.05\n' "$1" > "$dir/$1.toml"
}
rows='0,0,1,1,1\n0,1,1.5,1,1\n0,2,2,1,1\n1,0,5,5,-1\n1,1,5.5,5,-1\n1,2,6,5,-1\n'
csv_scen bom "\xEF\xBB\xBFcell,particle,x_um,y_um,direction\n$rows"
expect 0 "wrote" -- "$myxo" run "$dir/bom.toml" --out "$dir/bom"
csv_scen far "cell,particle,x_um,y_um,direction\n${rows/5.5,5/1e6,5}"
expect_line 2 "far.csv:6: position (1000000, 5) um is far outside the periodic box; allowed: -200 .. 220 um" -- "$myxo" run "$dir/far.toml" --out "$dir/far"
csv_scen wide "cell,particle,x_um,y_um,direction\n0,0,$(head -c 10000000 /dev/zero | tr '\0' 7)x,1,1\n"
expect_line 2 "wide.csv:2: x_um must be a finite number, got '7777.*\.\.\.'" -- "$myxo" run "$dir/wide.toml" --out "$dir/wide"
# Limits of the render options: exit 2, one line.
expect_line 2 "fps" -- "$myxo" render "$dir/run/trajectory.h5" --fps -1 --out "$dir/r.mp4"
expect_line 2 "fps" -- "$myxo" render "$dir/run/trajectory.h5" --fps nan --out "$dir/r.mp4"
expect_line 2 "samples" -- "$myxo" render "$dir/run/trajectory.h5" --samples 99 --out "$dir/r.mp4"
expect_line 2 "frame" -- "$myxo" render "$dir/run/trajectory.h5" --frame nan --out "$dir/r.png"
expect_line 2 "frame" -- "$myxo" render "$dir/run/trajectory.h5" --frame -1 --out "$dir/r.png"
# A folder holding a finished run is not overwritten without --overwrite; a refused --resume writes nothing.
small=(run demo --set output.duration=0.2 --set init.cells=8 --out "$dir/run")
cp "$dir/run/scenario.toml" "$dir/scenario.before"
expect_line 2 "$dir/run: holds a finished run (summary.json: complete).*--overwrite" -- "$myxo" "${small[@]}"
expect_line 2 "different scenario" -- "$myxo" "${small[@]}" --set init.cells=9 --resume
check "a refused --resume keeps scenario.toml" -- cmp -s "$dir/run/scenario.toml" "$dir/scenario.before"
expect 0 "wrote" -- "$myxo" "${small[@]}" --overwrite
expect_line 2 "finished run (summary.json: failed)" -- "$myxo" "${unstable[@]}"
# One run per folder: a second run fails at once (exit 2) and leaves the first's files alone;
# SIGTERM exits 143 with summary "interrupted"; a killed run's folder resumes (the lock dies with it).
long=(run demo --threads 1 --set output.frame_interval=0.2 --set output.duration=1000 --out "$dir/long")
frames_now() { grep -o '"frames": [0-9]*' "$dir/long/summary.json" 2>/dev/null | grep -o '[0-9]*$' || echo 0; }
wait_frames() {  # wait_frames N: until the long run's summary counts N more frames than when asked
  local base n
  base=$(frames_now)
  for _ in $(seq 600); do
    n=$(frames_now)
    [ "${n:-0}" -ge $((base + $1)) ] && return 0
    sleep 0.05
  done
  return 1
}
"$myxo" "${long[@]}" > "$dir/long1.log" 2>&1 & pid=$!
wait_frames 3
expect_line 2 "$dir/long: another myxo run holds this folder" -- "$myxo" "${long[@]}"
sleep 1.5
expect_line 2 "another myxo run holds this folder" -- "$myxo" "${long[@]}" --resume
expect_line 2 "another myxo run holds this folder" -- "$myxo" movie demo --set output.duration=0.1 --out "$dir/m.mp4" --trajectory "$dir/long/trajectory.h5"
kill -TERM "$pid"; wait "$pid"; rc=$?
check "SIGTERM exits 143 (got $rc)" -- [ "$rc" -eq 143 ]
check "an interrupted run's summary says interrupted" -- grep -q '"status": "interrupted"' "$dir/long/summary.json"
expect 0 "wrote" -- "$myxo" render "$dir/long/trajectory.h5" --frame 0.2 --out "$dir/long.png"
"$myxo" "${long[@]}" --resume > "$dir/long2.log" 2>&1 & pid=$!
wait_frames 3
kill -KILL "$pid"; wait "$pid" 2>/dev/null
"$myxo" "${long[@]}" --resume > "$dir/long3.log" 2>&1 & pid=$!
wait_frames 3  # a frame of this process: its signal handler is installed (a background job ignores SIGINT before)
kill -INT "$pid"; wait "$pid"; rc=$?
check "a killed run resumes, SIGINT exits 130 (got $rc)" -- [ "$rc" -eq 130 ]
expect 0 "wrote" -- "$myxo" render "$dir/long/trajectory.h5" --frame 2 --out "$dir/long.png"
echo "cli: $((checks - fails)) passed, $fails failed"
[ "$fails" -eq 0 ]
