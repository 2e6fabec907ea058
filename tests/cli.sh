#!/usr/bin/env bash
# The command line on bad input: each case must exit with the documented status, print a
# message naming the file (and line and field where there is one), and write no output
# file. Usage: cli.sh BOBSIM (run from the repository root).
set -u
bobsim=$1
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
pass=0 fail=0
# expect STATUS PATTERN ARGS...: exit status and a regular expression for stderr
expect() {
  local want=$1 pattern=$2; shift 2
  local err status
  err=$("$bobsim" "$@" 2>&1 >/dev/null); status=$?
  if [ "$status" -eq "$want" ] && grep -Eq -- "$pattern" <<<"$err"; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1)); echo "FAIL: bobsim $* -> status $status, stderr: $err"
  fi
}
expect 2 "unknown command" frobnicate
# docs/model-format.md's example error for a negative mass is what the loader prints
doc=$(grep -o 'bodies\.frame\.mass: must be [^`]*' docs/model-format.md | head -1)
got=$("$bobsim" simulate tests/bad/negative_mass.yaml 2>&1 | grep -o 'bodies\.frame\.mass: .*')
[ -n "$doc" ] && [ "$doc" = "$got" ] && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: model-format.md says '$doc', the loader '$got'"; }
# an option a command lists nowhere and does not use is refused with the reason, not
# accepted and ignored; --help lists only what the command uses
expect 2 "draw does not use --export-mjcf \(draw pictures" draw models/pendulum.yaml --out "$out/d.svg" --export-mjcf "$out/d.xml"
expect 2 "animate does not use --export-mjcf" animate models/pendulum.yaml --out "$out/a.gif" --export-mjcf "$out/a.xml"
expect 2 "modes does not use --backend \(the modes are the linear analysis" modes models/single_pivot.yaml --backend ode
expect 2 "modes does not use --dt" modes models/single_pivot.yaml --dt 0.001
expect 2 "info does not use --steady \(info describes the model" info models/single_pivot.yaml --steady
expect 2 "info does not use --backend" info models/single_pivot.yaml --backend mujoco
expect 2 "unknown option '--csv'" info models/single_pivot.yaml --csv "$out/i.csv"
expect 2 "sensitivity does not use --steady" sensitivity models/single_pivot.yaml --steady
expect 2 "unknown option '--states'" sweep models/single_pivot.yaml --param cadence=60:70:2 --states "$out/s.csv"
for f in d.svg d.xml a.gif a.xml i.csv s.csv; do
  [ ! -e "$out/$f" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a refused command wrote $f"; }
done
for cmd in info modes draw; do
  "$bobsim" $cmd --help | grep -qE -- "--backend|--dt |--export-mjcf|--steady" &&
    { fail=$((fail + 1)); echo "FAIL: $cmd --help lists an option it does not use"; } || pass=$((pass + 1))
done
"$bobsim" simulate --help | grep -q -- "--export-mjcf" && "$bobsim" animate --help | grep -q -- "--backend" &&
  ! "$bobsim" animate --help | grep -q -- "--export-mjcf" && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: simulate/animate --help"; }
# an output in a directory that does not exist (the README's out/ on a fresh clone): the
# message says so and how to make it; nothing is made or written
expect 7 "cannot write in directory $out/fresh/out: it does not exist \(make it first: mkdir -p $out/fresh/out\)" \
  simulate models/pendulum.yaml --csv "$out/fresh/out/run.csv"
[ ! -e "$out/fresh" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a directory was made"; }
expect 2 "no model file" simulate
expect 2 "cannot open" simulate models/missing.yaml
expect 2 "tests/bad/negative_mass.yaml:[0-9]+: bodies\.[a-z_]+\.mass" simulate tests/bad/negative_mass.yaml
expect 2 "tests/bad/syntax_error.yaml:[0-9]+: syntax error" simulate tests/bad/syntax_error.yaml
expect 2 "tests/bad/unknown_key.yaml:[0-9]+: " simulate tests/bad/unknown_key.yaml
expect 2 "--dt must be" simulate models/single_pivot.yaml --dt -1
expect 2 "--dt must be" simulate models/single_pivot.yaml --dt abc
expect 2 "--cadence must be" simulate models/single_pivot.yaml --cadence 0
expect 2 "--duration is for models without a turning driver" simulate models/slider_crank.yaml --duration 0.3
expect 2 "--revolutions needs a turning driver" simulate models/benchmarks/A01_simple_pendulum.yaml --revolutions 2
expect 2 "--legs must be" simulate models/single_pivot.yaml --legs sideways
expect 2 "--revolutions must be" simulate models/single_pivot.yaml --revolutions 2.5
expect 2 "--grade must be" simulate models/single_pivot.yaml --grade 80
expect 2 "unknown option" simulate models/single_pivot.yaml --frobnicate 1
expect 2 "no parameter 'nonesuch'" simulate models/single_pivot.yaml --param nonesuch=1
expect 2 "pivot_height" simulate models/single_pivot.yaml --param pivot_height=0.5
expect 2 "needs a model with a driver" simulate models/pendulum.yaml --legs fixed
expect 2 "--theta-origin must be top or horizontal" simulate models/single_pivot.yaml --theta-origin bottom
expect 2 "--theta-origin needs a model with a driver" simulate models/pendulum.yaml --theta-origin top
sed 's/theta_origin: [a-z]*/theta_origin: bottom/' models/single_pivot.yaml > "$out/origin.yaml"
expect 2 "origin.yaml:[0-9]+: driver.theta_origin: must be top or horizontal" simulate "$out/origin.yaml"
# an impossible geometry: a thigh too short to reach the pedal
expect 3 "tests/geometry/cannot_assemble.yaml:[0-9]+: bodies.(rocker|coupler|crank): the linkage cannot assemble" simulate tests/geometry/cannot_assemble.yaml --csv "$out/x.csv"
# a linkage that locks during the run: the run failed after its start (diverged), as on ODE
expect 4 "failed at t = 0.3[0-9]* s" simulate tests/geometry/locks_in_motion.yaml --csv "$out/x.csv"
[ -e "$out/x.csv" ] && { fail=$((fail + 1)); echo "FAIL: output written on failure"; }
expect 2 "a sweep is NAME=FROM:TO:N" sweep models/single_pivot.yaml --param cadence=80:90:1
expect 2 "sweep needs --param" sweep models/single_pivot.yaml
expect 2 "no parameter 'nonesuch'" sweep models/single_pivot.yaml --param nonesuch=1:2:2
# a sweep writes one CSV row per value and rider model
"$bobsim" sweep models/single_pivot.yaml --param cadence=80:84:2 --legs fixed --revolutions 1 \
    --csv "$out/sweep.csv" >/dev/null && [ "$(wc -l < "$out/sweep.csv")" -eq 3 ] \
  && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: sweep"; }
# a pivot-height sweep past the shock's stroke: the runs that top out are marked (the
# in_stroke column "no", the mm beyond full extension > 0, a warning), the one inside
# is not (pivot at the bottom bracket's height: the reference bike stays in its stroke)
"$bobsim" sweep models/single_pivot.yaml --param pivot_height=0:0.16:3 --legs fixed \
    --csv "$out/stroke.csv" >"$out/stroke.txt" 2>"$out/stroke.err"
if awk -F, 'NR == 2 && $8 == "yes" && $9 == 0 { a = 1 } NR == 4 && $8 == "no" && $9 > 1 { b = 1 }
            END { exit !(a && b) }' "$out/stroke.csv" && grep -q 'top+' "$out/stroke.txt" \
   && grep -q "left the shock's stroke" "$out/stroke.err"; then pass=$((pass + 1)); else
  fail=$((fail + 1)); echo "FAIL: stroke marks in the sweep"; cat "$out/stroke.csv"; fi
# simulate past the stroke says so, and by how much
"$bobsim" simulate models/single_pivot.yaml --param pivot_height=0.16 --legs fixed \
    >"$out/top.txt" 2>"$out/top.err"
grep -Eq "tops out: it reaches [0-9.]+ mm, [0-9.]+ mm beyond its full extension [0-9.]+ mm" \
    "$out/top.err" && grep -q "beyond full extension (mm)" "$out/top.txt" \
  && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: simulate's stroke report"; }
# uq past the stroke: a pivot height uniform over 0-0.16 m; the samples above ~0.11 m top
# out (a pivot that high extends the shock under the chain pull): each row says whether it
# stayed in the stroke and by how much it left it, the count goes to the summary and a
# warning to stderr; a sample inside the stroke has "yes" and 0
"$bobsim" uq models/single_pivot.yaml --vary pivot_height=uniform:0:0.16 --samples 8 --legs fixed \
    --revolutions 2 --quiet --csv "$out/uqs.csv" >"$out/uqs.txt" 2>"$out/uqs.err"
if [ "$(head -1 "$out/uqs.csv" | cut -d, -f8-10)" = "in_stroke,beyond_extension_mm,beyond_compression_mm" ] &&
   awk -F, 'NR > 1 && $8 == "no" && $9 > 0.5 { o++ } NR > 1 && $8 == "yes" && $9 == 0 && $10 == 0 { i++ }
            END { exit !(o >= 1 && i >= 1) }' "$out/uqs.csv" &&
   n=$(awk -F, 'NR > 1 && $8 == "no"' "$out/uqs.csv" | wc -l) &&
   grep -q "^# $n run(s) left the shock's stroke: up to [0-9.]* mm beyond full extension" "$out/uqs.txt" &&
   grep -q "warning: $n of 8 run(s) left the shock's stroke" "$out/uqs.err"; then pass=$((pass + 1)); else
  fail=$((fail + 1)); echo "FAIL: stroke marks in uq"; cat "$out/uqs.csv" "$out/uqs.err"; fi
# explore: a simulated design that leaves the stroke is infeasible by shock_in_motion
# (its CSV column), counted and warned about (no screening: every design simulated)
"$bobsim" explore models/four_bar.yaml --samples 64 --no-screen --quiet --csv "$out/exs.csv" \
    >"$out/exs.txt" 2>"$out/exs.err"
col=$(head -1 "$out/exs.csv" | tr ',' '\n' | grep -nx shock_in_motion | cut -d: -f1)
n=$(awk -F, -v c="${col:-0}" 'NR > 1 && c > 0 && $c != "" && $c > 0' "$out/exs.csv" | wc -l)
if [ -n "$col" ] && [ "$n" -ge 1 ] &&
   grep -q "^# $n simulated design(s) left the shock's stroke in the run, up to [0-9.]* mm" "$out/exs.txt" &&
   grep -q "warning: $n design(s) left the shock's stroke" "$out/exs.err"; then pass=$((pass + 1)); else
  fail=$((fail + 1)); echo "FAIL: stroke marks in explore (column ${col:-none}, $n rows)"; cat "$out/exs.err"; fi
# validate on a bike whose pivot sits 0.14 m up (a copy of models/): the cases that run it
# report the stroke left (the case's line and a warning); the shipped bike stays inside
mkdir -p "$out/vroot" && cp -r models "$out/vroot/" &&
  sed -i 's/^  pivot_height: {value: [0-9.e-]*,/  pivot_height: {value: 0.14,/' "$out/vroot/models/single_pivot.yaml"
"$bobsim" validate "single pivot" --models "$out/vroot" >"$out/vs.txt" 2>"$out/vs.err"
"$bobsim" validate "single pivot" >"$out/vs0.txt" 2>"$out/vs0.err"
if grep -q "^    stroke: [0-9]* run(s) of this case left the shock's stroke, up to [0-9.]* mm beyond full extension" "$out/vs.txt" &&
   grep -q "warning: validate single pivot.*left the shock's stroke" "$out/vs.err" &&
   ! grep -q "stroke:" "$out/vs0.txt"; then pass=$((pass + 1)); else
  fail=$((fail + 1)); echo "FAIL: stroke report in validate"; head -5 "$out/vs.txt" "$out/vs.err"; fi
# the excitation's table: simulate (over the measured revolution) and modes (held at
# equilibrium) print every share and the total, and the shares sum to it to round-off
for cmd in simulate modes; do
  "$bobsim" $cmd models/single_pivot.yaml --legs moving --excitation >"$out/exc.txt" 2>&1
  if grep -q "^reaction of gear" "$out/exc.txt" && grep -q "^inertia right_thigh" "$out/exc.txt" \
     && grep -q "^total (the shares' sum)" "$out/exc.txt" \
     && awk '/the shares sum to the total within/ { for (i = 1; i <= NF; i++) if ($i == "within") w = $(i + 1) }
             END { exit !(w != "" && w + 0 < 1e-8) }' "$out/exc.txt"; then pass=$((pass + 1)); else
    fail=$((fail + 1)); echo "FAIL: $cmd --excitation"; head -5 "$out/exc.txt"; fi
done
expect 2 "kinematics needs a bike" kinematics models/fourbar_linkage.yaml --from 0.1 --to 0.2
expect 2 "give the stroke" kinematics models/pendulum.yaml
expect 3 "does not assemble" kinematics models/single_pivot.yaml --from 0.02 --to 0.19
"$bobsim" kinematics models/four_bar.yaml --points 5 --csv "$out/kin.csv" >/dev/null \
  && [ "$(wc -l < "$out/kin.csv")" -eq 6 ] && pass=$((pass + 1)) \
  || { fail=$((fail + 1)); echo "FAIL: kinematics CSV"; }
expect 2 "--gear-cogs takes up to 16 whole numbers" kinematics models/four_bar.yaml --gear-cogs 11,x
expect 2 "--gear-cogs takes" kinematics models/four_bar.yaml --gear-cogs 11,,13
expect 2 "--gear-rings takes" kinematics models/four_bar.yaml --gear-rings 2
expect 2 "--gear-cogs lists 13 teeth twice" kinematics models/four_bar.yaml --gear-cogs 11,13,13
expect 2 "--brake: no body 'nosuch'" kinematics models/four_bar.yaml --brake nosuch
expect 2 "caliper must be on a suspension body" kinematics models/four_bar.yaml --brake frame
expect 2 "--vs-csv needs --vs" kinematics models/four_bar.yaml --vs-csv "$out/v.csv"
expect 2 "cannot open" kinematics models/four_bar.yaml --vs models/missing.yaml
# per gear: 3 cogs x 5 positions, for each of the two designs
"$bobsim" kinematics models/four_bar.yaml --points 5 --gear-cogs 11,21,42 --brake chain_stay \
  --vs models/four_bar_optimum.yaml --vs-csv "$out/kin_vs.csv" --gear-csv "$out/kin_gears.csv" \
  >/dev/null \
  && [ "$(wc -l < "$out/kin_vs.csv")" -eq 6 ] && [ "$(wc -l < "$out/kin_gears.csv")" -eq 31 ] \
  && [ "$(cut -d, -f1-3 "$out/kin_gears.csv" | sort -u | wc -l)" -eq 7 ] \
  && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: kinematics --vs and per-gear CSV"; }
# the shock's force curve: 4 x 5 lengths a design, the bumpers' part zero inside the stroke
"$bobsim" kinematics models/four_bar.yaml --points 5 --vs models/four_bar_optimum.yaml \
  --spring-csv "$out/kin_spring.csv" >/dev/null \
  && [ "$(wc -l < "$out/kin_spring.csv")" -eq 41 ] \
  && awk -F, 'NR > 1 && $3 > 0.005 && $3 < 0.030 && $5 != 0 { bad = 1 } END { exit bad }' "$out/kin_spring.csv" \
  && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: kinematics --spring-csv"; }
# beyond tipping (a 50 % grade): the natural solver warns that the front wheel would lift
# off, ODE (whose road only pushes) stops there
expect 0 "wheel 'front' would lift off" simulate models/single_pivot.yaml --grade 50 --revolutions 1
expect 4 "wheel 'front' lifted off the road" simulate models/single_pivot.yaml --grade 50 --backend ode
# a good run writes its CSV
"$bobsim" simulate models/single_pivot.yaml --revolutions 1 --csv "$out/ok.csv" >/dev/null \
  && [ "$(head -1 "$out/ok.csv")" = "t_s,theta_deg,s_m,d_m,ds_dt_m_s,damper_power_W,violation,gear_torque_Nm,chain_torque_Nm" ] \
  && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: good run"; }
# the ODE backend's settings (every command that runs a model, and benchmark): a bad
# value exits 2 naming the option, the setting and its range, and writes nothing
p=models/pendulum.yaml
expect 2 "--ode-stepper: .*bad value 'fast' for stepper \(must be world or quick\)" simulate $p --backend ode --ode-stepper fast --csv "$out/o.csv"
expect 2 "--ode-iterations: .*must be a whole number from 1 to 100000" simulate $p --backend ode --ode-iterations 0 --csv "$out/o.csv"
expect 2 "--ode-iterations: .*must be a whole number" compare $p --backends natural,ode --ode-iterations 2.5
expect 2 "--ode-sor-w: .*must be in \(0, 2\)" sweep models/single_pivot.yaml --backend ode --ode-sor-w 2
expect 2 "--ode-erp: .*erp must be in \(0, 1\]" benchmark A03 --backend ode --ode-erp 0 --csv "$out/o.csv"
expect 2 "--ode-cfm: .*cfm must be in \[1e-14, 1\]" simulate $p --backend ode --ode-cfm 1e-20
expect 2 "--ode-cfm needs a value" simulate $p --backend ode --ode-cfm
expect 2 "unknown option '--ode-frob'" simulate $p --backend ode --ode-frob 1
[ -e "$out/o.csv" ] && { fail=$((fail + 1)); echo "FAIL: a refused ODE setting wrote output"; }
"$bobsim" simulate $p --backend ode --duration 0.05 --ode-stepper quick --ode-iterations 50 >/dev/null \
  && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: --ode-stepper quick run"; }
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
