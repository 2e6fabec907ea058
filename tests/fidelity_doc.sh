#!/usr/bin/env bash
# The identification's table in docs/fidelity.md is what its commands print: every row
# (a gear relation and crank-angle origin with its fitted parameters) is reprinted by
# `tools/identify.sh --row GEAR ORIGIN PARAMS` (the fixed-leg row as the study measured
# it, the residuals, the mode, the leverage and anti-squat at sag, the leg effect, the
# cadence, grade and torque checks, the verdict), and every row of the cadence table by
# `tools/identify.sh --cadence` for the four designs, to the digits quoted; the four-bar's
# alternatives (assembly branch, gear relation's body, densities) by
# tools/fourbar_alternatives.sh.
#   tests/fidelity_doc.sh BOBSIM
set -u
export BOBSIM=$1
doc=docs/fidelity.md
pass=0 fail=0
rows=$(grep -E '^\| (relative|absolute) / (top|horizontal) \| shock_rate=' "$doc")
[ "$(wc -l <<<"$rows")" -eq 4 ] || { echo "FAIL: the identification table in $doc has not 4 rows"; echo "0 passed, 1 failed"; exit 1; }
declare -A params
while IFS= read -r line; do
  IFS='|' read -r _ combo p _ <<<"$line"
  read -r gear _ origin <<<"$combo"
  p=$(echo $p)
  params[$gear-$origin]=$p
  out=$(bash tools/identify.sh --row "$gear" "$origin" "$p" 2>/dev/null)
  if [ "$out" = "$line" ]; then pass=$((pass + 1)); else
    fail=$((fail + 1)); echo "FAIL: $gear / $origin: the doc says"; echo "  $line"; echo "the command prints"; echo "  $out"; fi
done <<<"$rows"
# the cadence table: | rpm | four pairs fixed / moving |
cad=$(grep -E '^\| [0-9]+ rpm \|' "$doc")
[ -n "$cad" ] || { fail=$((fail + 1)); echo "FAIL: no cadence table in $doc"; }
declare -A curve
for k in relative-top relative-horizontal absolute-top absolute-horizontal; do
  curve[$k]=$(bash tools/identify.sh --cadence "${k%-*}" "${k#*-}" "${params[$k]:-}" 2>/dev/null)
done
while IFS= read -r line; do
  rpm=$(awk -F'|' '{ print $2 + 0 }' <<<"$line")
  want="| $rpm rpm |"
  for k in relative-top relative-horizontal absolute-top absolute-horizontal; do
    want+=$(awk -v r="$rpm" '$1 == r { printf " %s / %s |", $2, $3 }' <<<"${curve[$k]}")
  done
  if [ "$want" = "$line" ]; then pass=$((pass + 1)); else
    fail=$((fail + 1)); echo "FAIL: cadence $rpm: the doc says '$line', the commands print '$want'"; fi
done <<<"$cad"
# the four-bar's alternatives (branch, gear relation's body, densities): every row of
# the doc's table is what tools/fourbar_alternatives.sh prints, and it has all seven
alt=$(bash tools/fourbar_alternatives.sh 2>/dev/null | grep -E '^\| [a-z_]+ \| ' | grep -v '^| four-bar variant')
doc_alt=$(grep -E '^\| (reference|branch_[a-z]+|gear_[a-z_]+|density_[a-z]+) \| ' "$doc")
[ "$(wc -l <<<"$doc_alt")" -eq 7 ] || { fail=$((fail + 1)); echo "FAIL: the four-bar alternatives table in $doc has not 7 rows"; }
while IFS= read -r line; do
  name=$(awk -F'|' '{ gsub(/ /, "", $2); print $2 }' <<<"$line")
  want=$(grep -F "| $name |" <<<"$alt" || true)
  if [ -n "$line" ] && [ "$want" = "$line" ]; then pass=$((pass + 1)); else
    fail=$((fail + 1)); echo "FAIL: four-bar $name: the doc says"; echo "  $line"; echo "the script prints"; echo "  $want"; fi
done <<<"$doc_alt"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
