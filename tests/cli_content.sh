#!/usr/bin/env bash
# The command line's output, by content (on the purpose-built pivot bike):
#  - exit statuses as the README's table gives them (0 success, 2 bad input, 3 a linkage
#    that cannot assemble, 4 a diverging simulation), in the one table EXIT_CASES below;
#  - a sweep row equals the simulate run with the same value (relation between runs);
#  - repeated runs are bit-identical, on both backends (determinism);
#  - the time-series CSV has the documented columns, one row per step, t = i dt,
#    d = s - s_eq, damper power = c (ds/dt)^2, and the mean of the power column over the
#    last revolution is the printed damper power; the sweep CSV has its columns;
#  - --cadence, --legs and --revolutions reach the run.
# Usage: cli_content.sh BOBSIM (run from the repository root).
set -u
bobsim=$1
model=models/validation/pivot_bike.yaml
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

# ---- exit statuses: STATUS|ARGUMENTS (edit here when the table in README.md changes) ----
EXIT_CASES=(
  "0|simulate $model --revolutions 1"
  "0|simulate $model --revolutions 1 --backend ode"
  "2|simulate models/missing.yaml"
  "2|simulate $model --dt 0.5"
  "2|simulate $model --cadence 400"
  "2|simulate $model --revolutions 0"
  "2|sweep $model --param cadence=80:90:1"
  "3|simulate tests/geometry/cannot_assemble.yaml"
  "4|simulate models/single_pivot.yaml --grade 50 --backend ode"
)
for c in "${EXIT_CASES[@]}"; do
  want=${c%%|*} args=${c#*|}
  # shellcheck disable=SC2086
  "$bobsim" $args >/dev/null 2>&1; got=$?
  [ "$got" -eq "$want" ] && ok || bad "bobsim $args: exit $got, expected $want"
done

# ---- a sweep row is the simulate run with that value ----------------------------------
value() { awk -v q="$2" 'index($0, q) == 1 { print $NF }' "$1"; }
"$bobsim" sweep $model --param cadence=70:90:3 --legs fixed --revolutions 2 --csv "$out/sweep.csv" >/dev/null ||
  bad "sweep failed"
[ "$(head -1 "$out/sweep.csv")" = "cadence,legs,mean_mm,amplitude_mm,phase_lag_forcing_deg,damper_power_W,speed_m_s,in_stroke,beyond_extension_mm,beyond_compression_mm,status,message" ] &&
  ok || bad "sweep CSV header: $(head -1 "$out/sweep.csv")"
[ "$(wc -l <"$out/sweep.csv")" -eq 4 ] && ok || bad "sweep CSV: $(wc -l <"$out/sweep.csv") lines, expected 1 + 3"
"$bobsim" simulate $model --cadence 80 --legs fixed --revolutions 2 >"$out/sim.txt" || bad "simulate failed"
row=$(awk -F, '$1 == 80' "$out/sweep.csv")
[ -n "$row" ] || bad "no sweep row at cadence 80: $(cat "$out/sweep.csv")"
IFS=, read -r _ legs mean amp lag power speed <<<"$row"
[ "$legs" = fixed ] && ok || bad "sweep row legs '$legs'"
same() { [ "$(printf "%.$3f" "$1")" = "$(printf "%.$3f" "$2")" ] && ok || bad "$4: sweep $1, simulate $2"; }
same "$mean" "$(value "$out/sim.txt" "mean (mm)")" 3 "mean (mm)"
same "$amp" "$(value "$out/sim.txt" "amplitude (mm)")" 3 "amplitude (mm)"
same "$lag" "$(value "$out/sim.txt" "phase lag (forcing deg)")" 2 "phase lag (deg)"
same "$power" "$(value "$out/sim.txt" "damper power (W)")" 4 "damper power (W)"
same "$speed" "$(value "$out/sim.txt" "speed implied by the gearing (m/s)")" 3 "implied speed (m/s)"
# the options reach the run: the header names them, and the implied speed is the
# gearing's at 80 rpm: 80 x 2 pi / 60 x 38 / 14 x 0.33 m/s (analytic)
grep -q "legs fixed, cadence 80.0 rpm" "$out/sim.txt" && ok || bad "simulate header: $(sed -n 2p "$out/sim.txt")"
expect_speed=$(awk 'BEGIN { printf "%.3f", 80 * 2 * atan2(0, -1) / 60 * 38 / 14 * 0.33 }')
same "$expect_speed" "$(value "$out/sim.txt" "speed implied by the gearing (m/s)")" 3 "implied speed at 80 rpm (analytic)"
"$bobsim" simulate $model --legs moving --revolutions 1 | grep -q "legs moving" && ok || bad "--legs moving not applied"

# ---- bit-identical repeated runs, both backends -----------------------------------------
for be in natural ode; do
  for k in 1 2; do
    "$bobsim" simulate $model --backend $be --revolutions 2 --csv "$out/$be$k.csv" >/dev/null || bad "$be run $k failed"
  done
  cmp -s "$out/${be}1.csv" "$out/${be}2.csv" && ok || bad "$be: two runs differ"
done

# ---- the time-series CSV ----------------------------------------------------------------
"$bobsim" simulate $model --revolutions 3 --csv "$out/ts.csv" >"$out/ts.txt" || bad "simulate --csv failed"
[ "$(head -1 "$out/ts.csv")" = "t_s,theta_deg,s_m,d_m,ds_dt_m_s,damper_power_W,violation,gear_torque_Nm,chain_torque_Nm" ] &&
  ok || bad "time-series header: $(head -1 "$out/ts.csv")"
per=$(sed -n 's/.*(\([0-9]*\) steps per revolution).*/\1/p' "$out/ts.txt")
seq_mm=$(value "$out/ts.txt" "static shock length (mm)")
pw=$(value "$out/ts.txt" "damper power (W)")
rows=$(($(wc -l <"$out/ts.csv") - 1))
[ "$rows" -eq $((3 * per + 1)) ] && ok || bad "time series: $rows rows for 3 revolutions of $per steps (+1)"
# c = 1200 N s/m (shock_damping in the model file); the step: a revolution at 84 rpm
# (60 / 84 s) over the steps per revolution printed
awk -F, -v dt="$(awk -v n="$per" 'BEGIN { printf "%.17g", 60 / 84 / n * 1000 }')" -v seq="$seq_mm" -v c=1200 -v per="$per" -v pw="$pw" -v rows="$rows" '
  NR == 1 { next }
  { i = NR - 2
    if ($1 - i * dt / 1000 > 2e-6 || i * dt / 1000 - $1 > 2e-6) bad_t++
    if ($4 - ($3 - seq / 1000) > 2e-9 || ($3 - seq / 1000) - $4 > 2e-9) bad_d++
    p = c * $5 * $5; if ($6 - p > 1e-6 + 1e-5 * p || p - $6 > 1e-6 + 1e-5 * p) bad_p++
    if (i >= rows - 1 - per && i < rows - 1) { sum += $6; n++ } }
  END { mean = sum / n
        if (bad_t || bad_d || bad_p) { printf "time series: %d t, %d d, %d power rows wrong\n", bad_t, bad_d, bad_p; exit 1 }
        if (mean - pw > 1e-4 || pw - mean > 1e-4) { printf "mean of the power column %.6f W, printed %s W\n", mean, pw; exit 1 } }
' "$out/ts.csv" && ok || bad "time-series values"

# --- output follows what the model has: a pendulum (no driver, no shock, no gear) and the
# slider-crank (a driver and a spring-damper, no wheels, no legs) are not described in
# bike words
"$bobsim" simulate models/pendulum.yaml --csv "$out/pend.csv" > "$out/pend.txt" 2>&1
[ "$(head -1 "$out/pend.csv")" = "t_s,violation" ] && ok || bad "pendulum CSV columns: $(head -1 "$out/pend.csv")"
grep -qi "nan" "$out/pend.csv" && bad "pendulum CSV has nan" || ok
grep -qE "legs|cadence|grade|crank" "$out/pend.txt" && bad "pendulum run header: $(sed -n 2p "$out/pend.txt")" || ok
"$bobsim" simulate models/slider_crank.yaml --csv "$out/sc.csv" > "$out/sc.txt" 2>&1
[ "$(head -1 "$out/sc.csv")" = "t_s,theta_deg,s_m,d_m,ds_dt_m_s,damper_power_W,violation" ] && ok ||
  bad "slider-crank CSV columns: $(head -1 "$out/sc.csv")"
sed -n 2p "$out/sc.txt" | grep -q "driver turning at 120.0 rpm" && ! grep -qE "legs|grade" "$out/sc.txt" && ok ||
  bad "slider-crank run header: $(sed -n 2p "$out/sc.txt")"
"$bobsim" simulate models/slider_crank.yaml --legs fixed 2>&1 | sed -n 2p | grep -q "driver held" && ok ||
  bad "slider-crank with the driver held: header"
"$bobsim" compare models/slider_crank.yaml --dt 0.005 2>&1 | head -1 | grep -qE "legs|grade" &&
  bad "slider-crank compare header names legs or grade" || ok
"$bobsim" animate models/pendulum.yaml --out "$out/pend.svg" --frames 3 > "$out/anim.txt" 2>&1
grep -q "pendulum: 3 frames of the run" "$out/pend.svg" && ! grep -qE "crank|shock" "$out/pend.svg" && ok ||
  bad "pendulum animation titles: $(grep -o 'pendulum: [^<]*' "$out/pend.svg" | head -1)"
grep -q "3 frames of the run" "$out/anim.txt" && ok || bad "animate's message: $(cat "$out/anim.txt")"
"$bobsim" sweep models/slider_crank.yaml --param cadence=100:120:2 --quiet > "$out/scs.txt" 2>&1
grep -qE "^ +cadence +driver " "$out/scs.txt" && grep -qE "^ +100 +turning " "$out/scs.txt" &&
  ! grep -qE "legs|moving|pedalling|speed" "$out/scs.txt" && ok || bad "slider-crank sweep in bike words: $(tail -3 "$out/scs.txt")"
err=$("$bobsim" sensitivity models/slider_crank.yaml 2>&1 >/dev/null)
grep -q "(base)" <<<"$err" && bad "sensitivity message: $err" || ok
grep -q "^bobsim: sensitivity: the base run" <<<"$err" && ok || bad "sensitivity message: $err"

# calibrate --starts N runs N local optimizations (the model's values and N - 1 Halton
# points), not N + 1: its header and its progress say so
calibrate=$(dirname "$bobsim")/calibrate
"$calibrate" models/single_pivot.yaml --starts 2 --max-evals 10 > "$out/cal.txt" 2> "$out/cal.err"
grep -qE "; 2 starts, [0-9]+ evaluations" "$out/cal.txt" && ok || bad "calibrate header: $(head -1 "$out/cal.txt")"
tr '\r' '\n' < "$out/cal.err" | grep -q "start 3/" && bad "calibrate ran a third start" || ok
# calibrate past the stroke: with the pivot 0.14 m up the bike tops out whatever the
# shock rate; the optimum's line says by how much, a warning names it, the CSV has the mm
# beyond full extension, and the evaluations that left the stroke are counted; the
# shipped bike's optimum stays inside ("stroke ok", no count)
sed 's/^  pivot_height: {value: [0-9.e-]*,/  pivot_height: {value: 0.14,/' models/single_pivot.yaml > "$out/sp14.yaml"
"$calibrate" "$out/sp14.yaml" --vars shock_rate --starts 1 --max-evals 10 --csv "$out/c14.csv" \
  > "$out/c14.txt" 2> "$out/c14.err"
grep -q "| stroke top+[0-9.]*$" "$out/c14.txt" && grep -q "^# [0-9]* of [0-9]* evaluations left the shock's stroke" "$out/c14.txt" &&
  grep -q "optimum 1 leaves the shock's stroke in the protocol run: [0-9.]* mm beyond full extension" "$out/c14.err" &&
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "beyond_extension_mm") c = i } NR == 2 { exit !(c && $c > 1) }' "$out/c14.csv" &&
  grep -q "| stroke ok$" "$out/cal.txt" && ! grep -q "evaluations left the shock's stroke" "$out/cal.txt" && ok ||
  bad "calibrate's stroke marks: $(grep stroke "$out/c14.txt" "$out/c14.err" | head -3)"

# every row says what it is: the steady run's two wall times are named apart and
# explained; sweep's phase lag names its degrees; optimize's count needs no "cache hits"
"$bobsim" simulate models/single_pivot.yaml --steady > "$out/steady.txt"
[ "$(grep -c '^wall time' "$out/steady.txt")" -eq 2 ] && [ "$(grep '^wall time' "$out/steady.txt" | cut -c1-34 | sort -u | wc -l)" -eq 2 ] &&
  grep -q "^# wall time to the answer: steady, the whole shooting" "$out/steady.txt" && ok ||
  bad "steady wall-time rows: $(grep 'wall time' "$out/steady.txt")"
"$bobsim" sweep models/single_pivot.yaml --param cadence=80:84:2 --legs fixed --revolutions 1 > "$out/sw.txt"
grep -q "lag (forcing deg)" "$out/sw.txt" && ! grep -q "phase (deg)" "$out/sw.txt" && ok || bad "sweep's phase column: $(grep legs "$out/sw.txt")"
"$bobsim" optimize models/four_bar.yaml --out "$out/o.yaml" --max-evals 10 --quiet > "$out/opt.txt" 2>&1
grep -q "after 10 evaluations, each a design simulated once" "$out/opt.txt" && ! grep -q "cache hits" "$out/opt.txt" && ok ||
  bad "optimize's evaluations line: $(grep NLopt "$out/opt.txt")"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
