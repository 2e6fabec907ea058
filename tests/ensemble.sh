#!/usr/bin/env bash
# The ensemble commands on the command line (sweep, explore, uq, optimize --multistart,
# tools/calibrate):
#  - mpirun -np 2 --oversubscribe gives the serial run's CSV and standard output byte for
#    byte (the results are gathered in task order whoever ran them);
#  - a run killed with SIGKILL and resumed with --resume ends with the uninterrupted run's
#    CSV, running only the tasks its checkpoint lacks (also when resumed on 2 ranks);
#  - a design that cannot assemble is a failed row with its status and reason, and the
#    run completes with status 0.
# Usage: ensemble.sh BOBSIM HAVE_MPI MPIEXEC. The MPI checks are skipped (with a message)
# when bobsim is built without MPI; the rest run anyway.
set -u
bobsim=$1
have_mpi=${2:-0}
mpiexec=${3:-}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
# Open MPI refuses to run as root without these (CI runs as root)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# Under the sanitizer tier the ranks run without LeakSanitizer: Open MPI's components,
# loaded with dlopen and unloaded by MPI_Finalize, keep what MPI_Init allocated, and LSan
# can no longer name (or suppress) them. The same commands run serially below keep it.
mpi() { ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0 \
        "$mpiexec" -np 2 --oversubscribe "$bobsim" "$@"; }
case $have_mpi in 1|ON|TRUE|YES|on|true|yes) have_mpi=1 ;; *) have_mpi=0 ;; esac
[ -n "$mpiexec" ] && [ -x "$(command -v "$mpiexec")" ] || have_mpi=0
[ $have_mpi = 1 ] || echo "ensemble.sh: bobsim is built without MPI (or no mpiexec): the MPI checks are skipped"

# ---- a design that cannot assemble is a failed row, the run completes -------------------
"$bobsim" explore models/four_bar.yaml --samples 24 --quiet --csv "$out/e1.csv" \
  --pareto "$out/p1.csv" >"$out/e1.out" 2>"$out/e1.err"; st=$?
[ $st -eq 0 ] && [ "$(wc -l <"$out/e1.csv")" -eq 25 ] && ok || bad "explore: status $st, $(cat "$out/e1.err")"
awk -F, '$2 == 3' "$out/e1.csv" | grep -q "does not assemble" && ok ||
  bad "explore: no failed row with status 3 and its reason: $(cut -d, -f1-3 "$out/e1.csv" | tr '\n' ' ')"
grep -q "failed with status 3 (does not assemble)" "$out/e1.out" && ok || bad "explore: the count of failures"
[ ! -e "$out/e1.csv.part" ] && ok || bad "explore: the checkpoint of a finished run is left"

# ---- serial and np 2 byte for byte: sweep, explore, uq ----------------------------------
sweep_args=(sweep models/single_pivot.yaml --param cadence=70:90:3 --param torque=40:60:2
            --legs both --revolutions 2)
uq_args=(uq models/single_pivot.yaml --vary torque=uniform:40:60 --vary shock_rate=normal:5%
         --samples 16 --revolutions 2 --quiet)
"$bobsim" "${sweep_args[@]}" --csv "$out/s1.csv" >"$out/s1.out" 2>/dev/null || bad "sweep failed"
"$bobsim" "${uq_args[@]}" --csv "$out/u1.csv" >"$out/u1.out" || bad "uq failed"
[ "$(head -1 "$out/s1.csv")" = "cadence,torque,legs,mean_mm,amplitude_mm,phase_lag_forcing_deg,damper_power_W,speed_m_s,in_stroke,beyond_extension_mm,beyond_compression_mm,status,message" ] &&
  [ "$(wc -l <"$out/s1.csv")" -eq 13 ] && ok || bad "sweep over two ranges: $(head -2 "$out/s1.csv")"
if [ $have_mpi = 1 ]; then
  mpi "${sweep_args[@]}" --csv "$out/s2.csv" >"$out/s2.out" 2>"$out/s2.err" || bad "np 2 sweep: $(cat "$out/s2.err")"
  cmp -s "$out/s1.csv" "$out/s2.csv" && cmp -s "$out/s1.out" "$out/s2.out" && ok || bad "np 2 sweep differs from serial"
  grep -q "on 2 ranks" "$out/s2.err" && ok || bad "np 2 sweep did not run on 2 ranks: $(cat "$out/s2.err")"
  mpi explore models/four_bar.yaml --samples 24 --quiet --csv "$out/e2.csv" --pareto "$out/p2.csv" \
    >"$out/e2.out" 2>"$out/e2.err" || bad "np 2 explore: $(cat "$out/e2.err")"
  cmp -s "$out/e1.csv" "$out/e2.csv" && cmp -s "$out/p1.csv" "$out/p2.csv" && cmp -s "$out/e1.out" "$out/e2.out" &&
    ok || bad "np 2 explore differs from serial"
  mpi "${uq_args[@]}" --csv "$out/u2.csv" >"$out/u2.out" 2>"$out/u2.err" || bad "np 2 uq: $(cat "$out/u2.err")"
  cmp -s "$out/u1.csv" "$out/u2.csv" && cmp -s "$out/u1.out" "$out/u2.out" && ok || bad "np 2 uq differs from serial"
fi

# ---- optimize --multistart: the distinct optima, the same on 2 ranks ---------------------
ms_args=(optimize models/four_bar.yaml --multistart 4 --max-evals 30 --quiet)
"$bobsim" "${ms_args[@]}" --out "$out/m1.yaml" --csv "$out/m1.csv" >"$out/m1.out" 2>"$out/m1.err"; st=$?
[ $st -eq 0 ] && grep -q "distinct optima" "$out/m1.out" && [ "$(wc -l <"$out/m1.csv")" -eq 5 ] &&
  "$bobsim" info "$out/m1.yaml" >/dev/null && ok || bad "multistart: status $st, $(cat "$out/m1.err")"
if [ $have_mpi = 1 ]; then
  mpi "${ms_args[@]}" --out "$out/m2.yaml" --csv "$out/m2.csv" >"$out/m2.out" 2>"$out/m2.err" ||
    bad "np 2 multistart: $(cat "$out/m2.err")"
  cmp -s "$out/m1.csv" "$out/m2.csv" && cmp -s <(sed 's/m1\.yaml/X/' "$out/m1.out") <(sed 's/m2\.yaml/X/' "$out/m2.out") &&
    ok || bad "np 2 multistart differs from serial"
fi

# ---- killed, then resumed: the uninterrupted run's CSV ----------------------------------
# --no-screen: every design is simulated, so the run lasts long enough (about 1 s) to be
# interrupted part-way on a fast machine (screened designs cost microseconds)
explore_args=(explore models/four_bar.yaml --samples 160 --protocol --revolutions 4 --no-screen)
"$bobsim" "${explore_args[@]}" --quiet --csv "$out/r0.csv" >/dev/null 2>&1 || bad "explore (reference) failed"
"$bobsim" "${explore_args[@]}" --quiet --csv "$out/r1.csv" >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 200); do # until a quarter of the rows are in the checkpoint (at most 20 s)
  [ -f "$out/r1.csv.part" ] && [ "$(wc -l <"$out/r1.csv.part")" -ge 13 ] && break
  sleep 0.1
done
kill -KILL $pid 2>/dev/null; wait $pid 2>/dev/null
rows=$(($(wc -l <"$out/r1.csv.part") - 1))
[ ! -e "$out/r1.csv" ] && [ "$rows" -ge 12 ] && [ "$rows" -lt 160 ] && ok ||
  bad "killed explore: $rows rows in the checkpoint, CSV $(ls "$out")"
cp "$out/r1.csv.part" "$out/r2.csv.part"
"$bobsim" "${explore_args[@]}" --csv "$out/r1.csv" --resume >/dev/null 2>"$out/r1.err"; st=$?
[ $st -eq 0 ] && cmp -s "$out/r0.csv" "$out/r1.csv" && ok || bad "resumed explore differs: status $st, $(cat "$out/r1.err")"
grep -q "$rows tasks read from the checkpoint" "$out/r1.err" && ok || bad "resumed explore re-ran tasks: $(cat "$out/r1.err")"
[ ! -e "$out/r1.csv.part" ] && ok || bad "the checkpoint of the resumed, finished run is left"
if [ $have_mpi = 1 ]; then # the same checkpoint resumed on 2 ranks
  mpi "${explore_args[@]}" --csv "$out/r2.csv" --resume >/dev/null 2>"$out/r2.err"; st=$?
  [ $st -eq 0 ] && cmp -s "$out/r0.csv" "$out/r2.csv" && ok || bad "explore resumed on 2 ranks differs: $(cat "$out/r2.err")"
fi
# SIGTERM: the samples done are written, the checkpoint kept, status 143; --resume finishes
"$bobsim" "${explore_args[@]}" --quiet --csv "$out/r4.csv" >/dev/null 2>"$out/r4.err" &
pid=$!
for _ in $(seq 1 200); do
  [ -f "$out/r4.csv.part" ] && [ "$(wc -l <"$out/r4.csv.part")" -ge 6 ] && break
  sleep 0.1
done
kill -TERM $pid; wait $pid; st=$?
done4=$(($(wc -l <"$out/r4.csv") - 1))
[ $st -eq 143 ] && [ "$done4" -ge 5 ] && [ "$done4" -lt 160 ] && [ -s "$out/r4.csv.part" ] &&
  grep -q "goes on from there" "$out/r4.err" && ok || bad "explore after SIGTERM: status $st, $done4 rows, $(cat "$out/r4.err")"
"$bobsim" "${explore_args[@]}" --quiet --csv "$out/r4.csv" --resume >/dev/null 2>&1 &&
  cmp -s "$out/r0.csv" "$out/r4.csv" && ok || bad "explore resumed after SIGTERM differs"
# another run's checkpoint is refused (status 2, the file and line named)
printf '# bobsim checkpoint 1 0000000000000000 48 30\n' >"$out/r3.csv.part"
"$bobsim" "${explore_args[@]}" --csv "$out/r3.csv" --resume >/dev/null 2>"$out/r3.err"; st=$?
[ $st -eq 2 ] && grep -q "r3.csv.part:1: the checkpoint is of another run" "$out/r3.err" && ok ||
  bad "another run's checkpoint: status $st, $(cat "$out/r3.err")"

# ---- calibrate on the driver: two combinations x 3 starts, one task each ----------------
# np 2 gives the serial output byte for byte (stdout, the optima's CSV, the candidate set);
# a run killed after its first start and resumed ends with the same files, running only
# the starts its checkpoint lacks; SIGTERM cuts the start in progress short, which stays
# out of the checkpoint (a resumed run runs it again, and ends with the same files)
calibrate=$(dirname "$bobsim")/calibrate
cal_args=(models/single_pivot.yaml --gear both --starts 3 --max-evals 10)
"$calibrate" "${cal_args[@]}" --csv "$out/c1.csv" --set "$out/cs1.csv" >"$out/c1.out" 2>"$out/c1.err"; st=$?
[ $st -eq 0 ] && [ "$(grep -c '^# calibrate .*gear relative, theta origin as the file' "$out/c1.out")" -eq 1 ] &&
  [ "$(grep -c '^# calibrate .*gear absolute, theta origin as the file' "$out/c1.out")" -eq 1 ] &&
  [ "$(head -1 "$out/c1.csv" | cut -d, -f1-3)" = "gear,theta_origin,shock_rate" ] &&
  awk -F, 'NR > 1 { g[$1]++ } END { exit !(g["relative"] >= 1 && g["absolute"] >= 1) }' "$out/c1.csv" &&
  grep -q "6 of 6 tasks done" "$out/c1.err" && [ ! -e "$out/c1.csv.part" ] && ok ||
  bad "calibrate over two gear relations: status $st, $(tail -3 "$out/c1.err")"
if [ $have_mpi = 1 ]; then
  mpi_cal() { ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0 \
              "$mpiexec" -np 2 --oversubscribe "$calibrate" "$@"; }
  mpi_cal "${cal_args[@]}" --csv "$out/c2.csv" --set "$out/cs2.csv" >"$out/c2.out" 2>"$out/c2.err" ||
    bad "np 2 calibrate: $(tail -3 "$out/c2.err")"
  cmp -s "$out/c1.out" "$out/c2.out" && cmp -s "$out/c1.csv" "$out/c2.csv" &&
    cmp -s "$out/cs1.csv" "$out/cs2.csv" && ok || bad "np 2 calibrate differs from serial"
  grep -q "on 2 ranks" "$out/c2.err" && ok || bad "np 2 calibrate did not run on 2 ranks: $(cat "$out/c2.err")"
fi
"$calibrate" "${cal_args[@]}" --csv "$out/c3.csv" --set "$out/cs3.csv" >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 300); do # until the first start is in the checkpoint (at most 30 s)
  [ -f "$out/c3.csv.part" ] && [ "$(wc -l <"$out/c3.csv.part")" -ge 2 ] && break
  sleep 0.1
done
kill -KILL $pid 2>/dev/null; wait $pid 2>/dev/null
crows=$(($(wc -l <"$out/c3.csv.part") - 1))
"$calibrate" "${cal_args[@]}" --csv "$out/c3.csv" --set "$out/cs3.csv" --resume >"$out/c3.out" 2>"$out/c3.err"; st=$?
[ $st -eq 0 ] && [ "$crows" -ge 1 ] && [ "$crows" -lt 6 ] && cmp -s "$out/c1.out" "$out/c3.out" &&
  cmp -s "$out/c1.csv" "$out/c3.csv" && cmp -s "$out/cs1.csv" "$out/cs3.csv" &&
  grep -q "$crows tasks read from the checkpoint" "$out/c3.err" && ok ||
  bad "calibrate killed after $crows starts and resumed: status $st, $(tail -2 "$out/c3.err")"
"$calibrate" "${cal_args[@]}" --csv "$out/c4.csv" >"$out/c4.out" 2>"$out/c4.err" &
pid=$!
for _ in $(seq 1 300); do
  [ -f "$out/c4.csv.part" ] && [ "$(wc -l <"$out/c4.csv.part")" -ge 2 ] && break
  sleep 0.1
done
kill -TERM $pid; wait $pid; st=$?
crows=$(($(wc -l <"$out/c4.csv.part") - 1))
done_starts=$(grep -c "^calibrate: start .* done" "$out/c4.err")
[ $st -eq 143 ] && [ "$crows" -eq "$done_starts" ] && [ "$crows" -lt 6 ] &&
  grep -q "^# interrupted by signal 15" "$out/c4.out" && grep -q "goes on from there" "$out/c4.err" && ok ||
  bad "calibrate after SIGTERM: status $st, $crows starts in the checkpoint, $done_starts done"
"$calibrate" "${cal_args[@]}" --csv "$out/c4.csv" --resume >"$out/c4.out" 2>/dev/null &&
  cmp -s "$out/c1.out" "$out/c4.out" && cmp -s "$out/c1.csv" "$out/c4.csv" && ok ||
  bad "calibrate resumed after SIGTERM differs"

# ---- bad input: status 2 and a message naming the option ---------------------------------
expect2() { # expect2 PATTERN ARGS...: status 2, the message matching PATTERN, no output file
  local pat=$1; shift
  "$bobsim" "$@" >"$out/b.out" 2>"$out/b.err"; local st=$?
  [ $st -eq 2 ] && grep -qE -- "$pat" "$out/b.err" && ok || bad "$*: status $st, $(cat "$out/b.err")"
}
expect2 "explore needs --samples" explore models/four_bar.yaml
expect2 "--samples must be a whole number" explore models/four_bar.yaml --samples 1e3x
expect2 "--design must be sobol, halton or lhs" explore models/four_bar.yaml --samples 4 --design grid
expect2 "--resume needs --csv" explore models/four_bar.yaml --samples 4 --resume
expect2 "has no parameter 'nonesuch'" explore models/four_bar.yaml --samples 4 --param nonesuch=1
expect2 "cadence is swept twice" sweep models/single_pivot.yaml --param cadence=60:80:2 --param cadence=70:90:2
expect2 "a distribution is uniform:LO:HI" uq models/single_pivot.yaml --vary torque=40 --samples 4
expect2 "needs LO < HI" uq models/single_pivot.yaml --vary torque=uniform:60:40 --samples 4
expect2 "has no parameter 'nonesuch'" uq models/single_pivot.yaml --vary nonesuch=normal:1:1 --samples 4
expect2 "--multistart must be a whole number" optimize models/four_bar.yaml --multistart 0 --out "$out/x.yaml"
expect2 "--csv goes with --multistart" optimize models/four_bar.yaml --csv "$out/x.csv" --out "$out/x.yaml"
[ ! -e "$out/x.yaml" ] && [ ! -e "$out/x.csv" ] && ok || bad "a refused run wrote its output"

echo "ensemble: $pass passed, $fail failed"
[ $fail -eq 0 ]
