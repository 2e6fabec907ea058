#!/usr/bin/env bash
# Robustness of the command line: each reproducer of a past crash, hang, injection or
# destroyed file exits with its documented status and message within 2 s, never with a
# signal; an output that is an input, or is not a regular file, is refused and every file
# is unchanged afterwards (by hash); an interrupted optimize or sweep keeps its work; and
# one check per row of the exit-status table in README.md.
# Usage: robust.sh BOBSIM (run from the repository root).
set -u
bobsim=$(realpath "$1")
# the scratch directory lies in the build tree, beside the program (not in the shared /tmp)
out=$(mktemp -d "$(dirname "$bobsim")/robust.XXXXXX")
# only the script's own shell removes the scratch directory (a subshell that ran this trap
# would take the directory from under the checks still to come; say so if one does)
trap 'if [ "$BASHPID" = "$$" ]; then rm -rf "$out"; else echo "robust.sh: EXIT trap in subshell $BASHPID" >&2; fi' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
# expect STATUS PATTERN ARGS...: within 2 s, that exit status, stderr matching PATTERN
expect() {
  local want=$1 pattern=$2; shift 2
  local err status
  err=$(timeout 2 "$bobsim" "$@" 2>&1 >/dev/null); status=$?
  if [ "$status" -eq "$want" ] && grep -Eq -- "$pattern" <<<"$err"; then ok; else
    bad "bobsim $* -> status $status (want $want), stderr: ${err:0:300}"; fi
}
sum() { sha256sum "$@" 2>/dev/null | cut -d' ' -f1; }
tools=$(dirname "$bobsim")
# expect_tool PROGRAM STATUS PATTERN ARGS...: the same for a program of tools/
expect_tool() {
  local prog=$1 want=$2 pattern=$3; shift 3
  local err status
  err=$(timeout 2 "$tools/$prog" "$@" 2>&1 >/dev/null); status=$?
  if [ "$status" -eq "$want" ] && grep -Eq -- "$pattern" <<<"$err"; then ok; else
    bad "$prog $* -> status $status (want $want), stderr: ${err:0:300}"; fi
}
# interrupt SIGNAL STATUS PATTERN ARGS...: bobsim ARGS stopped by SIGNAL after 1 s exits
# with STATUS within 2 s more, stderr matching PATTERN
interrupt() {
  local sig=$1 want=$2 pattern=$3; shift 3
  "$bobsim" "$@" >/dev/null 2>"$out/int.err" &
  local pid=$! st
  sleep 1
  kill -"$sig" $pid
  ( sleep 2; kill -KILL $pid 2>/dev/null ) & local guard=$!
  wait $pid; st=$?
  kill $guard 2>/dev/null; wait $guard 2>/dev/null
  if [ "$st" -eq "$want" ] && grep -Eq -- "$pattern" "$out/int.err"; then ok; else
    bad "bobsim $* stopped by $sig -> status $st (want $want), stderr: $(head -c 300 "$out/int.err")"; fi
}

# --- 1. step and sample arithmetic (was SIGSEGV, a negative sample count, UBSan) ---------
expect 2 "--dt must be a number in \[1e-07, 0.1\] s" simulate models/fourbar_linkage.yaml \
  --cadence 40 --dt 1.3969838612726965e-09 --revolutions 4
expect 2 "--dt must be" simulate models/fourbar_linkage.yaml --dt 1e-9
expect 2 "too many steps .* the limit is 2000000" simulate models/fourbar_linkage.yaml \
  --cadence 40 --dt 1e-7 --revolutions 1000
sed 's/cadence_rpm: cadence/cadence_rpm: 1e-300/' models/fourbar_linkage.yaml > "$out/slow.yaml"
expect 2 "too many steps" simulate "$out/slow.yaml"
# --- 2. no shell command through --plot ---------------------------------------------------
(cd "$out" && timeout 20 "$bobsim" sweep "$OLDPWD/models/single_pivot.yaml" --legs fixed \
   --revolutions 1 --param cadence=80:84:2 \
   --plot "p.png'; system('touch INJECTED'); set output 'q.png" >/dev/null 2>&1)
[ ! -e "$out/INJECTED" ] && [ -s "$out/p.png'; system('touch INJECTED'); set output 'q.png" ] \
  && ok || bad "sweep --plot with quotes: injected or no plot"
(cd "$out" && timeout 20 "$bobsim" kinematics "$OLDPWD/models/four_bar.yaml" --points 5 \
   --plot "k'
system('touch INJECTED2')
set output 'k2.png" >/dev/null 2>&1)
[ ! -e "$out/INJECTED2" ] && ok || bad "kinematics --plot with a newline: injected"
rm -f "$out"/*.png "$out"/*.png\'* 2>/dev/null
# --- 3. outputs never destroy files -------------------------------------------------------
cp models/pendulum.yaml "$out/m.yaml"
cp models/four_bar.yaml "$out/fb.yaml"
h_m=$(sum "$out/m.yaml") h_fb=$(sum "$out/fb.yaml")
expect 7 "is the input file" simulate "$out/m.yaml" --csv "$out/m.yaml"
expect 7 "is the input file" simulate "$out/m.yaml" --csv "$out/../$(basename "$out")/m.yaml"
ln -s m.yaml "$out/link.yaml"
expect 7 "symbolic link" simulate "$out/m.yaml" --csv "$out/link.yaml"
expect 7 "is the input file" optimize "$out/fb.yaml" --out "$out/fb.yaml" --max-evals 1
expect 7 "is the input file" optimize "$out/fb.yaml" --out "$out/o.yaml" --history "$out/fb.yaml"
expect 7 "is the input file" kinematics "$out/fb.yaml" --csv "$out/fb.yaml"
expect 7 "is the input file" sweep "$out/fb.yaml" --param cadence=80:84:2 --csv "$out/fb.yaml"
expect 7 "not a regular file \(a device\)" simulate "$out/m.yaml" --csv /dev/null
mkfifo "$out/fifo"
expect 7 "not a regular file \(a FIFO\)" simulate "$out/m.yaml" --csv "$out/fifo"
mkdir "$out/dir"
expect 7 "not a regular file \(a directory\)" simulate "$out/m.yaml" --csv "$out/dir"
expect 7 "given as two different outputs" optimize "$out/fb.yaml" --out "$out/o.yaml" \
  --history "$out/o.yaml"
# a missing directory is found before the work (within 2 s, not after the optimization)
expect 7 "cannot write in directory $out/missing" optimize "$out/fb.yaml" \
  --out "$out/missing/o.yaml" --max-evals 300
[ "$(sum "$out/m.yaml")" = "$h_m" ] && [ "$(sum "$out/fb.yaml")" = "$h_fb" ] && [ -p "$out/fifo" ] \
  && [ -d "$out/dir" ] && [ -L "$out/link.yaml" ] && [ -c /dev/null ] && ok \
  || bad "a refused output changed a file"
[ -z "$(ls -A "$out" | grep -v -e '^m.yaml$' -e '^fb.yaml$' -e '^fifo$' -e '^dir$' -e '^link.yaml$' -e '^slow.yaml$')" ] \
  && ok || bad "refusals left files behind: $(ls -A "$out")"
# --- 4. ODE never aborts (magnitudes checked before ODE sees them) --------------------------
expect 2 "springs.shock: .*rate 1e\+308 N/m outside" simulate models/four_bar.yaml --backend ode \
  --param shock_rate=1e308
sed 's/^    mass: 1.8 .*/    mass: 1e-320/' models/single_pivot.yaml > "$out/tiny.yaml"
expect 2 "tiny.yaml:[0-9]+: bodies.front_wheel: .*mass .* outside" simulate "$out/tiny.yaml" --backend ode
expect 2 "gravity.g: .*outside \[0, 100\]" simulate tests/bad/h_g_huge.yaml --backend ode
expect 2 "damping 1e\+308 N s/m outside" simulate tests/bad/h_damping_huge.yaml --backend ode
expect 2 "torques.rider: .*mean 1e\+308 N m outside" simulate models/four_bar.yaml --backend ode \
  --param torque=1e308
# --- 5-7, 12. the loader ----------------------------------------------------------------------
printf '%%\x80\n' > "$out/h.yaml"
expect 2 "h.yaml:1: \(file\): YAML directives" info "$out/h.yaml"
expect 2 "aliases expand to more than 200000 nodes" info tests/bad/h_alias_bomb.yaml
expect 2 "a mapping with more than 1000 keys" info tests/bad/h_many_keys.yaml
expect 2 "frob: unknown key" info tests/bad/h_long_list.yaml
expect 2 "a second YAML document" info tests/bad/h_second_document.yaml
expect 2 "tags \(!...\) are not supported" info tests/bad/h_tag_float.yaml
expect 2 "must be a number or a parameter name \(is '0x9'\)" info tests/bad/h_g_hex.yaml
expect 2 "override 9.99989e-321 outside the bounds" simulate models/single_pivot.yaml \
  --param shock_damping=1e-320
# --- 8. a bar between two fixed points with the wrong length ---------------------------------
expect 3 "bodies.bar: the linkage cannot assemble: points 'O' and 'P' are both fixed" \
  info tests/geometry/h_fixed_bar_wrong_length.yaml
expect 3 "the linkage cannot assemble" simulate tests/geometry/h_fixed_bar_wrong_length.yaml
expect 3 "the linkage cannot assemble" simulate tests/geometry/h_fixed_bar_wrong_length.yaml --backend ode
# --- 11. operating conditions have their ranges wherever they are set ------------------------
expect 2 "gravity.grade_percent: 1e\+308 % outside \[-50, 50\] %" simulate models/four_bar.yaml \
  --param grade=1e308
expect 2 "a sweep of cadence must stay within \[1, 300\] rpm" sweep models/single_pivot.yaml \
  --param cadence=0:100:3
expect 2 "a sweep of cadence must stay within" sweep models/single_pivot.yaml --param cadence=80:500:3
expect 2 "driver: cadence -84 rpm: must be >= 0" simulate models/four_bar.yaml --param cadence=-84
expect 2 "parameters.cadence: override -84 outside" simulate models/single_pivot.yaml --param cadence=-84
expect 2 "--grade must be" simulate models/single_pivot.yaml --grade 1000
# --- 9. interrupting optimize and sweep keeps the work ---------------------------------------
printf 'an,old,history\n' > "$out/h.csv"
"$bobsim" optimize models/four_bar.yaml --out "$out/best.yaml" --history "$out/h.csv" --quiet \
  --algo isres --max-evals 100000 >"$out/o.txt" 2>"$out/o.err" &
pid=$!
sleep 3 # some evaluations (about 20 ms each); ISRES runs for the whole budget
[ "$(cat "$out/h.csv")" = "an,old,history" ] && ok || bad "the old history was changed during the run"
kill -INT $pid; wait $pid; st=$?
fields=$(sed 's/"[^"]*"//g' "$out/h.csv" | awk -F, '{print NF}' | sort -u) # a quoted message may hold commas
rows=$(($(wc -l < "$out/h.csv") - 1))
[ "$st" -eq 130 ] && [ "$(wc -w <<<"$fields")" -eq 1 ] && [ "$rows" -ge 2 ] \
  && [ "$(tail -c1 "$out/h.csv" | od -An -c | tr -d ' ')" = '\n' ] \
  && grep -q "best feasible design so far .* is written to" "$out/o.err" \
  && "$bobsim" info "$out/best.yaml" >/dev/null && ok \
  || bad "optimize after SIGINT: status $st, $rows rows, fields '$fields', $(cat "$out/o.err")"
ls -A "$out" | grep -q '^\.' && bad "optimize left a temporary file: $(ls -A "$out")" || ok
"$bobsim" sweep models/single_pivot.yaml --param cadence=60:110:1000 --legs both --revolutions 4 \
  --csv "$out/s.csv" >/dev/null 2>"$out/s.err" &
pid=$!
sleep 1.5
kill -TERM $pid; wait $pid; st=$?
[ "$st" -eq 143 ] && grep -q "interrupted by signal 15 after" "$out/s.err" \
  && [ "$(awk -F, '{print NF}' "$out/s.csv" | sort -u)" = 12 ] && [ "$(wc -l < "$out/s.csv")" -ge 2 ] \
  && ok || bad "sweep after SIGTERM: status $st, $(cat "$out/s.err")"
# --- 10. the exit-status table, a check per row -----------------------------------------------
timeout 20 "$bobsim" simulate models/pendulum.yaml --csv "$out/ok.csv" >/dev/null 2>&1 \
  && [ -s "$out/ok.csv" ] && ok || bad "status 0: a good run"
cp models/single_pivot.yaml "$out/sp.yaml"
sed -i 's/shock_length_max: {value: [0-9.]*,/shock_length_max: {value: 0.150,/' "$out/sp.yaml"  # below the sag length
# (with the top-out bumper at the range's end the shock is held near it, so the sag's
# constraint is the most violated, else the motion's)
expect 1 "no feasible design found; most violated: shock_(at_sag|in_motion)" optimize "$out/sp.yaml" --vars pivot_height,shock_rate --out "$out/o1.yaml" --max-evals 1
[ ! -e "$out/o1.yaml" ] && ok || bad "status 1 wrote a design"
# validate: a case outside its tolerance is status 1 (a damper of 101 instead of 100 N s/m
# moves the driven damper's analytic power by 1 %), the table printed with FAIL
mkdir -p "$out/v/models/validation"
sed 's/damping: 100,/damping: 101,/' models/validation/driven_damper.yaml > "$out/v/models/validation/driven_damper.yaml"
vout=$(timeout 20 "$bobsim" validate "driven damper power" --models "$out/v" 2>&1); st=$?
[ "$st" -eq 1 ] && grep -q "FAIL" <<<"$vout" && grep -q "0 passed, 1 failed" <<<"$vout" && ok ||
  bad "status 1: validate with a failing case: status $st, ${vout:0:300}"
grep -qE '^\| 1 \|.*`optimize`.*`validate`' README.md && ok || bad "README's row 1 does not name validate's failed case"
vout=$(timeout 20 "$bobsim" validate "driven damper power" 2>&1); st=$?
[ "$st" -eq 0 ] && grep -q "1 passed, 0 failed" <<<"$vout" && ok || bad "validate one case: status $st"
expect 2 "no case's name contains" validate "no such case"
expect 2 "no models/ directory there" validate --models "$out/nowhere"
expect 2 "unknown option" simulate models/pendulum.yaml --frobnicate 1
expect 3 "the linkage cannot assemble" simulate tests/geometry/cannot_assemble.yaml
expect 3 "the linkage cannot assemble" simulate tests/geometry/cannot_assemble.yaml --backend ode
expect 4 "natural-coordinate solver failed at t = 0.3" simulate tests/geometry/locks_in_motion.yaml
expect 4 "ODE backend failed at t = " simulate tests/geometry/h_thigh_too_short.yaml --backend ode
expect 6 "no static equilibrium found" simulate tests/geometry/h_shock_too_soft.yaml
expect 6 "no static equilibrium found" simulate tests/geometry/h_shock_too_soft.yaml --backend ode
expect 6 "no static equilibrium found" optimize tests/geometry/h_shock_too_soft.yaml --vars cadence --out "$out/o6.yaml"
expect 7 "not a regular file" optimize models/four_bar.yaml --out "$out/o7.yaml" --history /dev/full
err=$(env PATH=/nonexistent "$bobsim" kinematics models/four_bar.yaml --points 5 \
      --plot "$out/k.png" 2>&1 >/dev/null); st=$?
[ "$st" -eq 7 ] && grep -q "gnuplot not found: no plot written" <<<"$err" && [ ! -e "$out/k.png" ] \
  && ok || bad "status 7 without gnuplot: $st, $err"
# --- 13. ODE never aborts, also when a world is destroyed after an ODE error -----------------
A01=models/benchmarks/A01_simple_pendulum.yaml
{ cat $A01; printf 'initial_velocity:\n  phi: 1e200\n'; } > "$out/spin.yaml"
{ cat $A01; printf 'initial_velocity:\n  phi: 9000\n'; } > "$out/spin9k.yaml"
for cmd in simulate compare; do
  expect 2 "spin.yaml:[0-9]+: initial_velocity.phi: rate 1e\+200 outside \[-10000, 10000\]" $cmd "$out/spin.yaml"
done
expect 2 "initial_velocity.phi: rate 1e\+200" benchmark "$out/spin.yaml" --backend ode
expect 4 "ODE backend failed at t = 0.001000 s: body 'link' moves too fast for the step" \
  simulate "$out/spin9k.yaml" --backend ode --duration 1
expect 4 "every run failed; the first: .*moves too fast" benchmark "$out/spin9k.yaml" --backend ode
sed '/^  rocker:/,/^coordinates:/ s/    density: rho_rocker/    mass: 0.45\n    inertia: 1e-8/' \
  models/four_bar.yaml > "$out/rocker.yaml"
err=$(timeout 20 "$bobsim" simulate "$out/rocker.yaml" --backend ode 2>&1 >/dev/null); st=$?
[ "$st" -eq 0 ] || [ "$st" -eq 4 ] && ok || bad "a light rocker on ODE: status $st, $err"
# --- 14. the programs of tools/ check their outputs as bobsim does ----------------------------
cp models/single_pivot.yaml "$out/sp2.yaml"; h_sp2=$(sum "$out/sp2.yaml")
ln -s sp2.yaml "$out/sp2link.csv"
expect_tool calibrate 7 "is the input file" "$out/sp2.yaml" --csv "$out/sp2.yaml" --starts 1
expect_tool calibrate 7 "symbolic link" "$out/sp2.yaml" --set "$out/sp2link.csv" --starts 1
expect_tool calibrate 7 "not a regular file \(a device\)" "$out/sp2.yaml" --csv /dev/full
expect_tool calibrate 7 "cannot write in directory $out/nodir" "$out/sp2.yaml" \
  --csv "$out/nodir/c.csv" --starts 64 --max-evals 10000
[ "$(sum "$out/sp2.yaml")" = "$h_sp2" ] && [ -L "$out/sp2link.csv" ] && ok \
  || bad "calibrate changed its input or a symbolic link's target"
"$tools/calibrate" models/single_pivot.yaml --starts 20 --csv "$out/cal.csv" >/dev/null \
  2>"$out/cal.err" &
pid=$!; sleep 1.5; kill -TERM $pid; wait $pid; st=$?
[ "$st" -eq 143 ] && grep -q "^cost," <(head -1 "$out/cal.csv" | sed 's/^[a-z_,]*,cost/cost/') \
  && ! ls -A "$out" | grep -q '^\.' && ok \
  || bad "calibrate after SIGTERM: status $st, $(head -c 300 "$out/cal.err"), $(ls -A "$out")"
# --- 15. every program parses numbers one strict way -------------------------------------------
expect_tool calibrate 2 "--starts must be a whole number in \[1, 64\] \(is '3x'\)" \
  models/single_pivot.yaml --starts 3x
expect_tool calibrate 2 "--weights must be four numbers" models/single_pivot.yaml --weights nan,1,1,1
expect_tool calibrate 2 "--weights must be four numbers" models/single_pivot.yaml --weights -1,1,1,1
expect_tool calibrate 2 "--dt must be a number in \[0.0001, 0.01\] s" models/single_pivot.yaml --dt 1e-300
expect_tool calibrate 2 "--vars: 'shock_rate' is named twice" models/single_pivot.yaml \
  --vars shock_rate,shock_rate
expect_tool bench 2 "nosuch.yaml: cannot open" nosuch.yaml
expect_tool bench 2 "--dt must be a number in \[1e-07, 0.1\] s \(is '0.5'\)" --dt 0.5
expect_tool bench 2 "--dt must be a number .* \(is '1e-3x'\)" --dt 1e-3x
expect_tool bench 2 "--repeat must be a whole number in \[1, 1000\] \(is '0'\)" --repeat 0
expect_tool bench 2 "--repeat must be a whole number .* \(is 'abc'\)" --repeat abc
expect_tool match_shock 2 "SP_STROKE_M must be a number in \[0.001, 1\] m \(is 'abc'\)" A B abc
expect_tool match_shock 2 "--param x=0x10: '0x10' is not a number" models/single_pivot.yaml \
  models/four_bar.yaml --param x=0x10
expect 2 "--dt takes up to 16 comma-separated steps in \[1e-07, 0.1\] s \(is '0x1p-9'\)" \
  compare models/pendulum.yaml --dt 0x1p-9
# --- 16. benchmark: steps and durations within the limits, signals, all rows failed ----------
sed 's/  duration: 10 .*/  duration: 1e4/; s/  dt: 1e-3 .*/  dt: 1e-7/' $A01 > "$out/b_steps.yaml"
expect 2 "b_steps.yaml:[0-9]+: benchmark.dt: 1e\+11 steps to the reference time \(the limit is 2000000\)" \
  benchmark "$out/b_steps.yaml"
sed 's/  duration: 10 .*/  duration: 1e308/' $A01 > "$out/b_long.yaml"
expect 2 "benchmark.duration: 1e\+308 s outside \(0, 10000\] s" benchmark "$out/b_long.yaml" --backend ode
sed 's/  dt: 1e-3 .*/  dt: 1e-300/' $A01 > "$out/b_tiny.yaml"
expect 2 "benchmark.dt: 1e-300 s outside \[1e-07, 0.1\] s" benchmark "$out/b_tiny.yaml"
sed 's/  duration: 10 .*/  duration: 0.01/; s/  dt: 1e-3 .*/  dt: 0.05/' $A01 > "$out/b_over.yaml"
expect 2 "benchmark.dt: 0.05 s is longer than the duration \(0.01 s\)" benchmark "$out/b_over.yaml"
sed '/^  reference:/,$d' $A01 > "$out/b_empty.yaml"; echo '  reference: {}' >> "$out/b_empty.yaml"
expect 2 "benchmark.reference: no reference value" benchmark "$out/b_empty.yaml"
expect 2 "--dt 1e-07 s: too many steps \(1e\+08 to the reference time 10 s" benchmark A01 --dt 1e-7
expect 4 "every run failed; the first: .*ODE backend failed" benchmark A01 --backend ode --dt 0.1
interrupt TERM 143 "benchmark interrupted by signal 15" benchmark A02_N40 --backend natural --dt 2e-5
# --- 17. interrupted runs leave no temporary file; the states are bounded ---------------------
mkdir "$out/st"
# (the signal comes after 1 s: during the run, or, on a fast idle machine, while the
# states are written; either way nothing is left)
interrupt INT 130 "interrupted by signal 2 (at t = |while writing .*: nothing written)" \
  simulate models/single_pivot.yaml --dt 2e-5 --revolutions 5 --states "$out/st/s.csv"
[ -z "$(ls -A "$out/st")" ] && ok || bad "interrupted simulate --states left $(ls -A "$out/st")"
expect 2 "whole states are kept for at most 33554432 numbers \(256 MiB" simulate \
  models/benchmarks/A02_nfourbar_N40.yaml --duration 10 --dt 6e-5 --states "$out/st/big.csv"
# --- 18. no hang inside the limits ----------------------------------------------------------
expect 2 "fifo: not a regular file \(a FIFO\): a model is read from a file" info "$out/fifo"
expect 2 "dir: not a regular file \(a directory\)" simulate "$out/dir"
expect 2 "too many steps \(8e\+06: 4 revolutions of 60 s" simulate models/single_pivot.yaml \
  --steady --cadence 1 --dt 3e-5
python3 tools/benchmark_models.py --write 120 10 "$out/n120.yaml" >/dev/null
expect 2 "ODE backend: 1000 steps of 241 bodies are too much work for dWorldStep" \
  simulate "$out/n120.yaml" --backend ode --duration 1
expect 2 "too much work for dWorldStep" benchmark "$out/n120.yaml" --backend ode
# --- 19. names reach outputs escaped ----------------------------------------------------------
sed -e 's/^  P1: /  "P,1": /' -e 's/\[O, P1\]/[O, "P,1"]/g' -e 's/^    P1\.\([xy]\):/    "P,1.\1":/' $A01 \
  > "$out/comma.yaml"
timeout 20 "$bobsim" simulate "$out/comma.yaml" --duration 0.01 --states "$out/comma.csv" >/dev/null 2>&1
python3 -c 'import csv,sys; r=list(csv.reader(open(sys.argv[1]))); sys.exit(not (len(r)>2 and len({len(x) for x in r})==1 and "P,1_x_m" in r[0]))' \
  "$out/comma.csv" && ok || bad "--states with a point named P,1: header and rows differ"
printf 'name: "a\033[31mred"\npoints:\n  O: {at: [0, 0], fixed: true}\n' > "$out/esc.yaml"
expect 2 "esc.yaml:1: name: holds a control character \(byte 0x1b\)" info "$out/esc.yaml"
printf 'name: x\npoints:\n  "O\\nP": {at: [0, 0], fixed: true}\n' > "$out/nl.yaml"
expect 2 "nl.yaml:3: points: a key holds a control character \(byte 0x0a\)" info "$out/nl.yaml"
sed 's/^name: .*/name: "a ]]> \& <b> name"/' models/pendulum.yaml > "$out/cdata.yaml"
timeout 20 "$bobsim" draw "$out/cdata.yaml" --out "$out/cdata.svg" >/dev/null 2>&1 \
  && xmllint --noout "$out/cdata.svg" 2>/dev/null && ok || bad "draw: a name with ]]> made the SVG ill-formed"
# --- 20. an interrupted animate leaves no temporary file ----------------------------------------
mkdir "$out/an"
interrupt TERM 143 "interrupted by signal 15: no plot written" animate models/single_pivot.yaml \
  --frames 400 --out "$out/an/a.gif"
[ -z "$(ls -A "$out/an")" ] && ok || bad "interrupted animate left $(ls -A "$out/an")"
# --- 21. no NaN printed as a result; write failures are status 7 --------------------------------
sed 's/damping: shock_damping/damping: 0/' models/single_pivot.yaml > "$out/undamped.yaml"
# (at 10 N m: the undamped reference bike stays within its stroke; at 42 N m its transient
# reaches the end stops: the shooting finds a periodic motion (the fast path's linearized
# start) or says that none settles, status 4, never a solver failure at the first step of
# a Newton iterate thrown into a bumper)
res=$(timeout 20 "$bobsim" simulate "$out/undamped.yaml" --steady --torque 10 2>&1); st=$?
[ "$st" -eq 0 ] && ! grep -qi "nan" <<<"$res" \
  && grep -q "damper power (W) .* n/a (relative to a steady value of 0)" <<<"$res" && ok \
  || bad "--steady with zero damping: status $st, $(grep -i nan <<<"$res")"
res=$(timeout 60 "$bobsim" simulate "$out/undamped.yaml" --steady --torque 42 2>&1); st=$?
{ { [ "$st" -eq 0 ] && grep -q "^# periodic steady state" <<<"$res" && ! grep -qi "nan" <<<"$res"; } ||
  { [ "$st" -eq 4 ] && grep -q "no periodic steady state found" <<<"$res"; }; } &&
  ! grep -q "solver failed" <<<"$res" && ok ||
  bad "--steady with zero damping at 42 N m: status $st, $(tail -1 <<<"$res")"
err=$( (trap '' XFSZ; ulimit -f 0; timeout 20 "$bobsim" modes models/single_pivot.yaml \
        --frf 40:130:5 --csv "$out/frf.csv" 2>&1 >/dev/null) ); st=$?
[ "$st" -eq 7 ] && [ ! -e "$out/frf.csv" ] && ok || bad "modes --frf --csv write failure: $st, $err"
# --- 22. the R-matrix method gives no silent wrong answer (issue's defect 4) -----------------
# digits FILE BACKEND DT: the correct digits of `bobsim benchmark` (its CSV), or "failed"
digits() {
  rm -f "$out/d.csv"
  timeout 60 "$bobsim" benchmark "$1" --backend "$2" --dt "$3" --csv "$out/d.csv" >/dev/null 2>&1
  awk -F, 'NR == 2 { print ($10 == 0 ? $5 : "failed") }' "$out/d.csv" 2>/dev/null
}
# at_least VALUE MIN: VALUE is a number >= MIN
at_least() { awk -v v="$1" -v m="$2" 'BEGIN { exit !(v + 0 == v && v >= m) }'; }
# the user's plain files: A01 with only the point coordinates to choose from, A02 without
# its integrator: key
sed -e '/^coordinates:/,/^$/d' -e '/^independent:/d' $A01 > "$out/a01_plain.yaml"
grep -v '^integrator:' models/benchmarks/A02_nfourbar_N2.yaml > "$out/a02_plain.yaml"
{ cat "$out/a02_plain.yaml"; echo 'independent: [B0.x]'; } > "$out/a02_b0x.yaml"
# A01, Cartesian coordinates only: the partition follows the swing (x and y exchanged as
# R grows), second order: 0.6 digits a halving (it was 2.08 digits at 1e-3 s, 1.16 at 2.5e-4 s)
d1=$(digits "$out/a01_plain.yaml" rmatrix 1e-3) d4=$(digits "$out/a01_plain.yaml" rmatrix 2.5e-4)
at_least "$d1" 2.9 && at_least "$d4" 4.0 && at_least "$(awk -v a="$d4" -v b="$d1" 'BEGIN{print a-b}')" 1.1 \
  && ok || bad "A01 with Cartesian coordinates on rmatrix: $d1 digits at 1e-3 s, $d4 at 2.5e-4 s"
# A02 from the plain file: `auto` passes the ten flat positions (it was 0.84 digits at
# 1e-3 s, silently, and failed at 0.714 s at 1e-4 s)
d1=$(digits "$out/a02_plain.yaml" natural 1e-3) d4=$(digits "$out/a02_plain.yaml" natural 1e-4)
at_least "$d1" 2.9 && at_least "$d4" 5.0 && ok \
  || bad "A02 without its integrator: key: $d1 digits at 1e-3 s, $d4 at 1e-4 s"
# the R-matrix method named: stopped with status 4 and the time, never a wrong answer
expect 4 "R-matrix method\) failed at t = 0\.7144.*near a singular position.*integrator: ali3p" \
  simulate "$out/a02_plain.yaml" --backend rmatrix --dt 1e-4 --duration 1
# with B0.x named independent, B0.x reaches its turning point at the flat position and the
# steps there lose energy (1e-3 to 0.15 J each at 1e-3 s): the energy monitor stops it
expect 4 "R-matrix method\) failed at t = 0\.71[0-9]* s: the step changed the energy by -0\.0[0-9]+ J" \
  simulate "$out/a02_b0x.yaml" --backend rmatrix --dt 1e-3 --duration 1
# and `auto` leaves the R-matrix method for ALI3-P as |R| grows there (second order: 2.57
# digits at 1e-3 s, 4.57 at 1e-4 s)
d1=$(digits "$out/a02_b0x.yaml" natural 1e-3)
at_least "$d1" 2.4 && ok || bad "A02 with B0.x independent on auto: $d1 digits at 1e-3 s"
# --- 23. one exit status per row of the table (the issue's defect 11) -------------------------
# an angle relation that holds the driven crank: the constraints contradict each other
# once the driver turns, so the linkage cannot assemble as driven (was 4 on natural with
# "cannot start the augmented Lagrangian integrator", and 0 on rmatrix, which dropped the
# redundant row and ran a crank that turned against its relation)
sed '/^angle_relations:/a\  - {name: crank held, vector: [10, 11], relative_to: frame, angle_deg: 0}' \
  models/single_pivot.yaml > "$out/held.yaml"
for be in natural rmatrix ode; do
  expect 3 "held.yaml:[0-9]+: [^ ]+: the linkage cannot assemble as driven: the angle constraint of '(theta|crank held)'" \
    simulate "$out/held.yaml" --revolutions 1 --backend $be
done
expect 0 "" simulate "$out/held.yaml" --revolutions 1 --legs fixed   # held legs: consistent
# a massless tail hinged to A01's mass: ALI3-P's leading matrix is singular; that start
# failure exited 5, the same message with no consistent accelerations 4: now both 4
sed -e 's/^  P1: {at: \[1, 0\], mass: 1.0}.*/  P1: {at: [1, 0], mass: 1.0}\n  Q: [1.5, 0]/' \
    -e 's/^  link: {points: \[O, P1\], mass: 0}.*/  link: {points: [O, P1], mass: 0}\n  tail: {points: [P1, Q], mass: 0}/' \
    -e '/^independent:/d' $A01 > "$out/tail.yaml"
for be in ali3p ali3p4; do
  expect 4 "cannot start the augmented Lagrangian integrator: no consistent accelerations at t = 0 s" \
    simulate "$out/tail.yaml" --duration 1 --backend $be
done
# --- 24. the smaller defects (the issue's defect 12) ---------------------------------------
# the messages give the real bounds
expect 2 "--steady-tol must be a number in \[1e-12, 0.1\] \(is '1e-13'\)" simulate \
  models/single_pivot.yaml --steady --steady-tol 1e-13
expect 2 "--rel must be a number in \[1e-6, 0.2\] \(is '1e-7'\)" sensitivity \
  models/single_pivot.yaml --rel 1e-7
# a hanging chain of 10 links (10 degrees of freedom): info shows it, auto runs it on
# ALI3-P, the R-matrix method (fixed arrays of 8) refuses it with the reason; ODE runs it
python3 - "$out/chain10.yaml" <<'PY'
import sys
n = 10
t = ["name: hanging chain", "gravity: {g: 9.81, grade_percent: 0}", "points:",
     "  P0: {at: [0, 0], fixed: true}"]
t += [f"  P{i}: [{0.1 * i:.1f}, 0]" for i in range(1, n + 1)]
t += ["bodies:"] + [f"  link{i}: {{points: [P{i-1}, P{i}], mass: 0.1, inertia: 1e-4}}"
                    for i in range(1, n + 1)]
open(sys.argv[1], "w").write("\n".join(t + ["start: assembled"]) + "\n")
PY
timeout 20 "$bobsim" info "$out/chain10.yaml" 2>/dev/null | grep -Eq "^bodies +10$" && ok \
  || bad "info refuses a chain of 10 links"
expect 0 "" simulate "$out/chain10.yaml" --duration 0.5 --dt 1e-3
expect 2 "10 degrees of freedom with its driver; the R-matrix method, the statics, the steady state and modes take at most 8 \(integrator: ali3p" \
  simulate "$out/chain10.yaml" --duration 0.5 --backend rmatrix
expect 0 "" simulate "$out/chain10.yaml" --duration 0.5 --dt 1e-3 --backend ode
# the slider-crank with a 1000 m guide: ALI3-P passes (the slider's row is the point's
# distance from its line; its 1000-times-larger Jacobian entries starved the penalty)
sed 's/  G: {at: \[1, 0\], fixed: true}/  G: {at: [1000, 0], fixed: true}/' models/slider_crank.yaml \
  > "$out/guide1000.yaml"
for be in ali3p ali3p4 natural; do
  d1=$(digits "$out/guide1000.yaml" $be 1e-3)
  at_least "$d1" 12 && ok || bad "slider-crank with a 1000 m guide on $be: $d1 digits"
done
# ALI3-P4 on the reference bike at its default step: the failure names the step and the
# backward sub-step, never a negative time
expect 4 "ALI3-P4\) failed in the step from t = 0.000000 to 0.00[0-9]+ s: its sub-step 2 of 3 \(-0.0085 s, backwards in time\)" \
  simulate models/single_pivot.yaml --backend ali3p4
# a ring and a cog on the same centre: refused (the chain force was silently 0)
sed 's/  cog: {body: rear_wheel, centre: 5,/  cog: {body: right_crank, centre: 10,/' \
  models/single_pivot.yaml > "$out/samecentre.yaml"
expect 2 "samecentre.yaml:[0-9]+: chain.cog: the cog's centre '10' is 0 m from the ring's '10'.*no straight run" \
  info "$out/samecentre.yaml"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
