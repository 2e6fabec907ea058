#!/usr/bin/env bash
# The engines this bobsim was built with (`bobsim --version`), and what a command does
# when one is requested that is absent or whose every run fails:
#  - the engines line lists natural and ode always, mujoco when built; when mujoco is not
#    built, the reason line says why (the configuration's finding);
#  - an engine that is not built, requested by --backend (simulate, optimize, benchmark)
#    or --backends (compare), is exit status 2 with that reason, before any work;
#  - compare exits with the runs' status (4) when every run of a requested backend failed
#    (ODE at a 90 ms step comes apart on the reference bike), after printing its table.
# .ci/run runs this file against a build configured without OpenGL (the fresh-machine
# case) as well as in CTest.
#   tests/engines.sh BOBSIM
set -u
bobsim=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
ver=$("$bobsim" --version) && ok || bad "--version exits $?"
engines=$(sed -n 's/^engines: //p' <<<"$ver")
case "$engines" in "natural (rmatrix, ali3p, ali3p4), ode"*) ok ;; *) bad "engines line '$engines'" ;; esac
m=models/single_pivot.yaml
if grep -q mujoco <<<"$engines"; then
  echo "mujoco is built: checking that it runs"
  grep -q '^not built' <<<"$ver" && bad "mujoco listed as built and as not built" || ok
  "$bobsim" simulate models/pendulum.yaml --backend mujoco > /dev/null 2>&1 && ok ||
    bad "simulate --backend mujoco exits $?"
else
  reason=$(sed -n 's/^not built: mujoco: //p' <<<"$ver")
  echo "mujoco is not built: $reason"
  [ -n "$reason" ] && ok || bad "no reason given for the missing mujoco engine"
  for cmd in "simulate $m --backend mujoco" "compare $m --backends natural,mujoco" \
             "benchmark A01 --backend mujoco" "sweep $m --param cadence=60:70:2 --backend mujoco" \
             "optimize models/four_bar.yaml --backend mujoco --out $tmp/o.yaml"; do
    # shellcheck disable=SC2086
    "$bobsim" $cmd > "$tmp/out" 2> "$tmp/err"; st=$?
    [ $st -eq 2 ] && ok || bad "$cmd: exit $st, wanted 2"
    grep -qF "$reason" "$tmp/err" && grep -q "not built" "$tmp/err" && ok ||
      bad "$cmd: the message does not give the reason: $(head -2 "$tmp/err")"
    [ ! -s "$tmp/out" ] && ok || bad "$cmd: printed output before refusing: $(head -2 "$tmp/out")"
    [ ! -e "$tmp/o.yaml" ] && ok || bad "$cmd: wrote its output"
  done
  # no advice to install what is installed: the message is the configuration's finding
  grep -q "install libmujoco-dev and rebuild" "$tmp/err" && bad "the old advice" || ok
fi
# every run of a requested backend failed: the runs' status, the table printed
"$bobsim" compare $m --backends natural,ode --dt 0.09 > "$tmp/out" 2> "$tmp/err"; st=$?
[ $st -eq 4 ] && ok || bad "compare with every ODE run failed: exit $st, wanted 4"
grep -q '^ode .*failed:' "$tmp/out" && ok || bad "compare: no failed ODE row in the table"
grep -q "every run on ode failed" "$tmp/err" && ok || bad "compare: stderr does not say why: $(cat "$tmp/err")"
# one failed step among good ones is a row, not a failed comparison
"$bobsim" compare $m --backends natural,ode --dt 0.09,0.005 > /dev/null 2>&1; st=$?
[ $st -eq 0 ] && ok || bad "compare with one failed ODE step: exit $st, wanted 0"
# The ODE and MuJoCo engines are modules loaded on first use (sim/engine_module.h), when
# this bobsim is built so (the ODE module is then beside the program).
if "$bobsim" simulate $m --backend ode --revolutions 1 > /dev/null 2>&1 &&
   LD_DEBUG=files "$bobsim" simulate $m --backend ode --revolutions 1 2>&1 >/dev/null |
     grep -q 'file=.*bobsim-ode\.so'; then
  echo "ode is a module: checking that it loads only when used"
  # a command that runs the natural solver maps neither engine's library, nor MPI's
  # (a module too, loaded only under an MPI launcher: tests/ensemble.sh runs that)
  LD_DEBUG=files "$bobsim" info $m > /dev/null 2> "$tmp/ld"
  grep -qE 'file=[^ ]*lib(ode|mujoco|mpi)\.so' "$tmp/ld" && bad "info loads an engine: $(grep -oE 'file=[^ ]*lib(ode|mujoco|mpi)[^ ]*' "$tmp/ld" | head -2)" || ok
  LD_DEBUG=files "$bobsim" simulate $m --revolutions 1 > /dev/null 2> "$tmp/ld"
  grep -qE 'file=[^ ]*lib(ode|mujoco|mpi)\.so' "$tmp/ld" && bad "simulate (natural) loads an engine" || ok
  LD_DEBUG=files "$bobsim" sweep $m --param cadence=60:70:2 > /dev/null 2> "$tmp/ld"
  grep -qE 'file=[^ ]*lib(ode|mujoco|mpi)\.so' "$tmp/ld" && bad "a serial sweep loads an engine or MPI" || ok
  # no module where it is looked for: exit 2 naming the module, nothing printed; the
  # natural solver runs as before
  mkdir "$tmp/none"
  BOBSIM_MODULE_DIR=$tmp/none "$bobsim" simulate $m --backend ode > "$tmp/out" 2> "$tmp/err"; st=$?
  [ $st -eq 2 ] && ok || bad "ode module absent: exit $st, wanted 2"
  grep -q "bobsim-ode.so cannot be loaded: not found in $tmp/none" "$tmp/err" && ok ||
    bad "ode module absent: the message does not say so: $(head -2 "$tmp/err")"
  [ ! -s "$tmp/out" ] && ok || bad "ode module absent: printed output before refusing"
  BOBSIM_MODULE_DIR=$tmp/none "$bobsim" simulate $m --revolutions 1 > /dev/null 2>&1 && ok ||
    bad "natural simulate needs a module"
  # a file of that name that is not a module of this bobsim is refused, not called
  printf 'not a shared object\n' > "$tmp/none/bobsim-ode.so"
  BOBSIM_MODULE_DIR=$tmp/none "$bobsim" compare $m --backends natural,ode > "$tmp/out" 2> "$tmp/err"; st=$?
  [ $st -eq 2 ] && grep -q "bobsim-ode.so cannot be loaded: $tmp/none/bobsim-ode.so" "$tmp/err" && ok ||
    bad "a broken ode module: exit $st: $(head -2 "$tmp/err")"
fi
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
