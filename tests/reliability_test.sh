#!/usr/bin/env bash
# Reliability through the myxo executable (issue 15): a full disk and failed writes exit non-zero
# with one line naming the file and leave the flushed frames readable; SIGTERM/SIGINT stop a run
# at its next step (exit 143/130, summary "interrupted") and --resume is bit for bit.
# The full-disk checks mount small tmpfs file systems and need root; without it they are skipped
# (said once). Usage: reliability_test.sh MYXO_BINARY SCRATCH_DIR [PYTHON3 with h5py]
set -u
myxo=$1
dir=$2
py=${3:-/usr/bin/python3}
rm -rf "$dir" && mkdir -p "$dir"
fails=0 checks=0
mounts=()
cleanup() { for m in "${mounts[@]}"; do umount "$m" 2>/dev/null; done; }
trap cleanup EXIT
pass() { checks=$((checks + 1)); echo "ok: $1"; }
fail() { checks=$((checks + 1)); fails=$((fails + 1)); echo "FAIL: $1"; }
check() { local what=$1; shift; if "$@"; then pass "$what"; else fail "$what"; fi; }
# run_out CODE PATTERN -- command...: exit CODE, stderr exactly one line holding PATTERN.
run_out() {
  local code=$1 pattern=$2; shift 3
  local err rc
  err=$(timeout -k 2 60 "$@" 2>&1 >/dev/null); rc=$?
  if [ "$rc" -eq "$code" ] && grep -q -- "$pattern" <<<"$err" && [ "$(wc -l <<<"$err")" -eq 1 ]; then
    pass "$* -> exit $rc, one line: $err"
  else
    fail "$* -> exit $rc (want $code, one line with '$pattern'): ${err:0:600}"
  fi
}
status() { sed -n 's/^  "status": "\(.*\)",$/\1/p' "$1/summary.json" 2>/dev/null; }
has_h5py=0
"$py" -c 'import h5py' 2>/dev/null && has_h5py=1
frames() { "$py" -c 'import h5py,sys; print(h5py.File(sys.argv[1], "r")["particles/cells/position/time"].shape[0])' "$1" 2>/dev/null; }
# on_grid FILE INTERVAL_S TOTAL: "yes" when the file's frames are exactly the frame times 0, I, 2I, ...
# and fewer than TOTAL (a stopped run keeps whole intervals only, whenever the signal came).
on_grid() { "$py" -c '
import h5py, sys
t = h5py.File(sys.argv[1], "r")["particles/cells/position/time"][()]
dt, total = float(sys.argv[2]), int(sys.argv[3])
ok = 0 < len(t) < total and all(abs(x - k * dt) <= 1e-9 * dt for k, x in enumerate(t))
print("yes" if ok else "no: %d frames at %s s" % (len(t), list(t)))' "$@" 2>&1; }
digest() {  # sha256 of every frame's positions, directions and times
  "$py" -c '
import h5py, hashlib, sys
f = h5py.File(sys.argv[1], "r"); h = hashlib.sha256()
for k in ("particles/cells/position/value", "observables/direction/value", "particles/cells/position/time"):
    h.update(f[k][()].tobytes())
print(h.hexdigest())' "$1"
}
# tmpfs KB: a fresh small file system at $dir/tmpfs_KB (root only); prints its path.
tmpfs() {
  local m=$dir/tmpfs_$1
  mkdir -p "$m" && mount -t tmpfs -o "size=$1k" tmpfs "$m" || return 1
  mounts+=("$m")
  echo "$m"
}
root=0
if [ "$(id -u)" -eq 0 ] && m=$(tmpfs 8) && umount "$m"; then root=1; else echo "SKIP: full-disk checks need root (mount -t tmpfs)"; fi

small=(demo --threads 1 --set init.cells=10 --set output.duration=0.6 --set output.frame_interval=0.01)  # 61 frames

# ---- 1. a full disk: no crash, one line, flushed frames readable, resumable once there is room
if [ $root -eq 1 ]; then
  for kb in 24 32 40 48; do
    m=$(tmpfs $kb)
    run_out 1 "$m/run/trajectory.h5: no space left" -- "$myxo" run "${small[@]}" --out "$m/run"
    check "$kb KB: summary.json says \"error\"" test "$(status "$m/run")" = error
    umount "$m"
  done
  m=$(tmpfs 320)  # room for the file and some frames
  run_out 1 "[Nn]o space left" -- "$myxo" run "${small[@]}" --out "$m/run"  # the trajectory's or the summary's
  check "320 KB: summary.json says \"error\"" test "$(status "$m/run")" = error
  check "320 KB: myxo analyze reads the frames flushed before the disk filled" \
    "$myxo" analyze "$m/run/trajectory.h5" --no-plots --out "$dir/an320"
  if [ $has_h5py -eq 1 ]; then
    n=$(frames "$m/run/trajectory.h5")
    check "320 KB: h5py opens the trajectory, $n frames (1..60)" test "${n:-0}" -ge 1 -a "${n:-0}" -lt 61
  fi
  mount -o remount,size=4m "$m"
  check "320 KB, then 4 MB: --resume completes the run" "$myxo" run "${small[@]}" --out "$m/run" --resume
  check "resumed: summary.json says \"complete\"" test "$(status "$m/run")" = complete
  cp "$m/run/trajectory.h5" "$dir/frames61.h5"  # for the movies below
  umount "$m"
fi

# ---- 2. signals: a stop at the next step, exit 143/130, --resume bit for bit
# 3.6 simulated min take 5 s of wall time on an idle 2-core machine, 15 s loaded: a signal sent 1 s
# after frame 0 always comes before the end.
sig=(demo --threads 1 --set output.duration=3.6 --set output.frame_interval=1.2)
"$myxo" run "${sig[@]}" --out "$dir/whole" >/dev/null 2>&1
check "uninterrupted run completes" test "$(status "$dir/whole")" = complete
# start_then SIGNAL OUT: start the run, send SIGNAL 1 s after frame 0 (an interval takes 1.7-5 s of
# wall time here, so the signal may come after frame 1: the checks below hold either way), print
# the exit code and the milliseconds from the signal to the exit.
start_then() {
  local t0 t1 rc
  "$myxo" run "${sig[@]}" --out "$2" >/dev/null 2>&1 &
  local pid=$!
  for _ in $(seq 100); do [ -s "$2/summary.json" ] && break; sleep 0.1; done
  sleep 1
  t0=$(date +%s%N); kill "-$1" $pid; wait $pid; rc=$?; t1=$(date +%s%N)
  echo "$rc $(((t1 - t0) / 1000000))"
}
read -r rc ms <<<"$(start_then TERM "$dir/term")"
check "SIGTERM: exit 143 (got $rc)" test "$rc" -eq 143
check "SIGTERM: stopped within 1 s ($ms ms)" test "$ms" -lt 1000
check "SIGTERM: summary says \"interrupted\"" test "$(status "$dir/term")" = interrupted
if [ $has_h5py -eq 1 ]; then
  # 4 frames (0, 1.2, 2.4, 3.6 min) when complete: a stopped run holds whole intervals, none partial
  check "SIGTERM: only whole frame intervals kept (the partial one dropped): $(on_grid "$dir/term/trajectory.h5" 72 4)" \
    test "$(on_grid "$dir/term/trajectory.h5" 72 4)" = yes
fi
check "SIGTERM: --resume completes" "$myxo" run "${sig[@]}" --out "$dir/term" --resume
if [ $has_h5py -eq 1 ]; then
  check "SIGTERM + --resume: bit-identical to the uninterrupted run" \
    test "$(digest "$dir/term/trajectory.h5")" = "$(digest "$dir/whole/trajectory.h5")"
else
  echo "SKIP: no h5py for $py: resume not compared bit for bit"
fi
read -r rc ms <<<"$(start_then INT "$dir/int")"
check "SIGINT: exit 130 (got $rc) within 1 s ($ms ms)" test "$rc" -eq 130 -a "$ms" -lt 1000

# myxo movie: stops at the next step too, and the movie plays up to its last frame.
"$myxo" movie "${sig[@]}" --out "$dir/sig.mp4" >/dev/null 2>"$dir/movie.err" &
pid=$!
for _ in $(seq 100); do [ -e "$dir/sig.mp4" ] && break; sleep 0.1; done
sleep 1.5
kill -TERM $pid; wait $pid; rc=$?
check "movie + SIGTERM: exit 143 (got $rc)" test "$rc" -eq 143
want=$(sed -n 's/.* holds the \([0-9]*\) frames made so far/\1/p' "$dir/movie.err")
got=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$dir/sig.mp4" 2>/dev/null)
check "movie + SIGTERM: the .mp4 decodes all ${want:-?} frames it says it holds (ffprobe: ${got:-none})" \
  test -n "$want" -a "${got:-x}" = "${want:-y}"

# myxo sweep: its runs stop at the next step.
printf 'scenario = "demo"\nseeds = [1, 2]\nparallel = 2\nset = ["output.duration=3.6", "output.frame_interval=1.2"]\n' > "$dir/sweep.toml"
"$myxo" sweep "$dir/sweep.toml" --out "$dir/sweep" >/dev/null 2>&1 &
pid=$!
for _ in $(seq 100); do compgen -G "$dir/sweep/*/summary.json" >/dev/null && break; sleep 0.1; done
sleep 1
t0=$(date +%s%N); kill -TERM $pid; wait $pid; rc=$?; t1=$(date +%s%N)
ms=$(((t1 - t0) / 1000000))
check "sweep + SIGTERM: exit 143 (got $rc) within 2 s ($ms ms)" test "$rc" -eq 143 -a "$ms" -lt 2000
check "sweep + SIGTERM: table.csv says interrupted, not failed" \
  sh -c "grep -q ',interrupted\$' '$dir/sweep/table.csv' && ! grep -q 'failed' '$dir/sweep/table.csv'"

# ---- 3. failed writes of movies and analyses report failure
traj=$dir/whole/trajectory.h5
ln -sf /dev/full "$dir/full.avi"
run_out 1 "full.avi: cannot write (No space left on device)" -- "$myxo" render "$traj" --out "$dir/full.avi"
mkdir -p "$dir/fakebin"
printf '#!/bin/sh\nwhile IFS= read -r l; do case "$l" in "set output "*) o=${l#set output \\"}; o=${o%%\\"};; esac; done < "$1"\nprintf "\\211PNG\\r\\n" > "$o"\n' > "$dir/fakebin/gnuplot"
chmod +x "$dir/fakebin/gnuplot"
run_out 1 "gnuplot exited 0 but wrote no complete PNG" -- env PATH="$dir/fakebin:$PATH" "$myxo" analyze "$traj" --out "$dir/an_fake"
if [ $root -eq 1 ]; then
  m=$(tmpfs 40)
  run_out 1 "$m/m.mp4" -- "$myxo" render "$dir/frames61.h5" --out "$m/m.mp4"
  check "full disk: no partial m.mp4 left" test ! -e "$m/m.mp4"
  run_out 1 "$m/m.avi" -- "$myxo" render "$dir/frames61.h5" --out "$m/m.avi"
  check "full disk: no partial m.avi left" test ! -e "$m/m.avi"
  umount "$m"
  big=$dir/term/trajectory.h5
  for kb in 8 16 24; do  # here analysis.json, then a PNG (0 bytes), then a PNG (8 KiB) no longer fits
    m=$(tmpfs $kb)
    run_out 1 "$m/an/" -- "$myxo" analyze "$big" --out "$m/an"
    umount "$m"
  done
fi

echo "$((checks - fails))/$checks reliability checks passed"
[ "$fails" -eq 0 ]
