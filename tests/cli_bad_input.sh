#!/usr/bin/env bash
# The command line under bad input (ctest: cli_bad_input): SIGTERM ends a run as Ctrl-C does
# (summary, log and curve written, exit 130); a folder being written is locked; a folder of
# an earlier run is refused unless --replace; --resume is refused where it cannot go on;
# --quiet never hides a failure; render --size
# is parsed strictly; the command line's own errors exit 2 naming the option, --help lists
# every option with its unit, --version the git commit. Usage: cli_bad_input.sh FACET SOURCE_DIR SCRATCH_DIR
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
# --resume: a run that draws frames (the demo), a folder with no checkpoint, with --replace.
expect resume_frames 1 "draws frames" -- "$FACET" run "$DEMO" --out "$DIR/run" --resume
expect resume_replace 2 "excludes" -- "$FACET" run "$DROP" --out "$DIR/run" --resume --replace
# --quiet: silent when it works, never when it fails.
expect quiet_ok 0 "" -- "$FACET" run "$DROP" --out "$DIR/q1" --quiet --set run.duration=0.01
[ -s "$DIR/quiet_ok.err" ] && { echo "FAIL quiet_ok printed:"; cat "$DIR/quiet_ok.err"; fail=1; }
expect quiet_error 1 "overlap at the start" -- "$FACET" run "$DROP" --out "$DIR/q2" --quiet \
  --set particles.d6.count=2 --set "particles.d6.positions=[[0,0,0.1],[0,0,0.115]]"
expect quiet_folder 1 "error" -- "$FACET" run "$DROP" --out /dev/null/x --quiet
expect resume_none 1 "holds no checkpoint to resume" -- "$FACET" run "$DROP" --out "$DIR/q1" --resume
for size in 0x0 4294967936x720 640x480junk 641x480; do
  expect "size_$size" 1 "error: --size $size" -- "$FACET" render "$DROP" --size "$size" \
    --from "$DIR/q1/final.facet" --out "$DIR/render"
done
# The command line's own errors (CLI11): exit 2 and the option named; help and version exit 0.
expect no_command 2 "no command given" -- "$FACET"
expect unknown_command 2 "unknown command .nonsense." -- "$FACET" nonsense
expect unknown_option 2 "not expected.*--outt" -- "$FACET" run "$DROP" --outt "$DIR/x"
expect missing_value 2 "\-\-out" -- "$FACET" run "$DROP" --out
expect bad_threads 2 "\-\-threads: Value many" -- "$FACET" run "$DROP" --threads many
expect bad_density 2 "\-\-density: '-1': expected a density in kg/m^3 above 0" -- \
  "$FACET" info sphere --diameter 0.01 --density -1
expect bench_no_which 2 "facet bench --help" -- "$FACET" bench
expect version 0 "^facet [0-9.]* (git commit [0-9a-f]\{12\}" -- "$FACET" --version
expect help 0 "Subcommands:" -- "$FACET" --help
# Every option of a command in its help, with its unit where it has one.
expect run_help 0 "" -- "$FACET" run --help
for opt in "--out DIR" "--set KEY=VALUE" "--from SNAPSHOT" "--threads N" "--quiet" "--replace" "--resume"; do
  grep -q -- "$opt" "$DIR/run_help.out" || { echo "FAIL run --help lacks $opt"; fail=1; }
done
expect info_help 0 "" -- "$FACET" info --help
for opt in "--volume V .*(m^3)" "--diameter D .*(m)" "--density RHO=1000 .*(kg/m^3)" "--scale"; do
  grep -q -- "$opt" "$DIR/info_help.out" || { echo "FAIL info --help lacks $opt"; fail=1; }
done
exit $fail
