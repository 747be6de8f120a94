#!/usr/bin/env bash
# The command line under bad input (ctest: cli_bad_input): SIGTERM ends a run as Ctrl-C does
# (summary, log and curve written, exit 130); a folder being written is locked; a folder of
# an earlier run is refused unless --replace; --quiet never hides a failure; render --size
# is parsed strictly. Usage: cli_bad_input.sh FACET SOURCE_DIR SCRATCH_DIR
set -u
FACET=$1 SRC=$2 DIR=$3/cli_bad_input
rm -rf "$DIR" && mkdir -p "$DIR"
fail=0
expect() {  # expect NAME WANTED_RC PATTERN -- command...
  local name=$1 want=$2 pat=$3
  shift 4
  "$@" >"$DIR/$name.out" 2>"$DIR/$name.err"
  local rc=$?
  if [ "$rc" != "$want" ] || { [ -n "$pat" ] && ! grep -q -- "$pat" "$DIR/$name.out" "$DIR/$name.err"; }; then
    echo "FAIL $name: exit $rc (wanted $want), output:"; cat "$DIR/$name.out" "$DIR/$name.err"
    fail=1
  else
    echo "ok   $name"
  fi
}
DEMO=$SRC/scenes/demo.toml
DROP=$SRC/scenes/calibration_drop_d6.toml

# A run in the background, a second one into its folder, then SIGTERM.
"$FACET" run "$DEMO" --out "$DIR/run" --threads 1 >"$DIR/bg.out" 2>&1 &
pid=$!
for _ in $(seq 100); do grep -q "\[fill\]\|fill:" "$DIR/bg.out" 2>/dev/null && break; sleep 0.1; done
sleep 1
expect locked 1 "another facet run is writing" -- "$FACET" run "$DEMO" --out "$DIR/run" --replace
kill -TERM $pid
wait $pid
rc=$?
if [ $rc = 130 ] && grep -q '"status": "interrupted"' "$DIR/run/summary.json" &&
   [ -s "$DIR/run/log.txt" ] && grep -q "SIGTERM" "$DIR/run/log.txt"; then
  echo "ok   sigterm"
else
  echo "FAIL sigterm: exit $rc"; cat "$DIR/bg.out"; ls "$DIR/run"; fail=1
fi
expect earlier 1 "holds the outputs of an earlier run" -- "$FACET" run "$DEMO" --out "$DIR/run"
expect replace 0 "replaced the earlier run's outputs" -- \
  "$FACET" run "$DROP" --out "$DIR/run" --replace --set run.duration=0.01
grep -q '"scene": "calibration_drop_d6"' "$DIR/run/summary.json" && ! [ -e "$DIR/run/settled.facet" ] &&
  echo "ok   replaced" || { echo "FAIL replaced"; fail=1; }
# --quiet: silent when it works, never when it fails.
expect quiet_ok 0 "" -- "$FACET" run "$DROP" --out "$DIR/q1" --quiet --set run.duration=0.01
[ -s "$DIR/quiet_ok.err" ] && { echo "FAIL quiet_ok printed:"; cat "$DIR/quiet_ok.err"; fail=1; }
expect quiet_error 1 "overlap at the start" -- "$FACET" run "$DROP" --out "$DIR/q2" --quiet \
  --set particles.d6.count=2 --set "particles.d6.positions=[[0,0,0.1],[0,0,0.115]]"
expect quiet_folder 1 "error" -- "$FACET" run "$DROP" --out /dev/null/x --quiet
for size in 0x0 4294967936x720 640x480junk 641x480; do
  expect "size_$size" 1 "error: --size $size" -- "$FACET" render "$DROP" --size "$size" \
    --from "$DIR/q1/final.facet" --out "$DIR/render"
done
exit $fail
