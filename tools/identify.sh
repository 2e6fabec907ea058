#!/usr/bin/env bash
# The identification over every combination of the two discrete choices the study leaves
# open: the gear relation (relative, absolute angles) and the crank angle's origin (top
# dead centre, horizontal). For each combination:
#   1. tools/calibrate fits the fixed-leg row (mean -6.61 mm, amplitude 7.61 mm, phase lag
#      91 crank deg, damper power 10.3 W; the study's 4-revolution protocol at a 2 ms step)
#      with the shock's rate and damping, the main pivot's height (0-0.22 m) and the shock's
#      frame mount, the leverage ratio at sag kept in 2.0-3.5 and the sag length following
#      the mount (the bike sits at sag in its drawn attitude): one calibrate run for the
#      four combinations, its starts the tasks of the ensemble driver, on 2 MPI ranks when
#      built with MPI (IDENTIFY_NP=N: N ranks, 1: serial; the same fits either way);
#   2. the best fit's checks against the study's conclusions, on the periodic steady state:
#      the leg effect (moving against fixed legs: power, mean, amplitude), the cadence trend
#      over 58-110 rpm (both leg models), the grade effect 0-12 %, the torque effect
#      34-84 N m; and its suspension mode (bobsim modes) and leverage ratio and anti-squat
#      at sag (bobsim kinematics).
# Prints one markdown table row per combination (docs/fidelity.md), then the cadence
# curves side by side, and the wall and CPU time of the fits.
#
#   tools/identify.sh                        the whole identification (fits and checks)
#   tools/identify.sh --row GEAR ORIGIN "NAME=VALUE ..."
#                                            the checks of one design: its table row
#   tools/identify.sh --cadence GEAR ORIGIN "NAME=VALUE ..."
#                                            its cadence curves (rpm, fixed W, moving W)
# The statements (docs/fidelity.md says why each threshold):
#   legs:    moving legs dissipate less, with a larger compression and a smaller amplitude
#   cadence: the moving-leg power falls at every step from 58 to 110 rpm (2 rpm steps)
#   grade:   the moving-leg power changes by less than 10 % from 0 to 12 %
#   torque:  the moving-leg power grows faster than the torque from 34 to 84 N m
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
bobsim=${BOBSIM:-build/tools/bobsim}
calibrate=build/tools/calibrate
sp=models/single_pivot.yaml
vars=shock_rate,shock_damping,pivot_height,shock_mount_x,shock_mount_y
starts=${IDENTIFY_STARTS:-6} evals=${IDENTIFY_EVALS:-120} # the fits (the defaults are the documented run)

num() { awk -v q="$1" 'index($0, q) == 1 { for (i = 1; i <= NF; i++) if ($i ~ /^[-+]?[0-9.]+$/) { print $i; exit } }'; }

# opts GEAR ORIGIN PARAMS: the command-line options of a design
opts() {
  local o=(--gear "$1" --theta-origin "$2") p
  for p in $3; do o+=(--param "$p"); done
  echo "${o[@]}"
}

row() { # GEAR ORIGIN PARAMS
  local gear=$1 origin=$2 params=$3 o
  o=$(opts "$gear" "$origin" "$params")
  local proto mean amp phc pow mode lev as
  proto=$($bobsim simulate $sp --legs fixed --dt 0.002 $o --quiet)
  mean=$(num "mean (mm)" <<<"$proto"); amp=$(num "amplitude (mm)" <<<"$proto")
  phc=$(num "phase lag (crank deg)" <<<"$proto"); pow=$(num "damper power (W)" <<<"$proto")
  mode=$($bobsim modes $sp --legs fixed $o | awk '$1 == 1 { print $2 " Hz, " $4; exit }')
  read -r lev as < <($bobsim kinematics $sp --points 5 $(for p in $params; do echo --param "$p"; done) |
    awk -v sag="$(sed -n 's/.*shock_sag=\([0-9.]*\).*/\1/p' <<<"$params")" \
      'NR > 2 && (sag == "" || ($1 / 1000 - sag) ^ 2 < 1e-8) { print $5, $8; exit }')
  local res
  res=$(awk -v m="$mean" -v a="$amp" -v p="$phc" -v w="$pow" 'BEGIN {
    printf "%+.1f / %+.1f / %+.1f / %+.1f %%", 100 * (m / -6.61 - 1), 100 * (a / 7.61 - 1),
      100 * (p / 91 - 1), 100 * (w / 10.3 - 1) }')
  # the leg effect on the steady state
  local sf sm
  sf=$($bobsim simulate $sp --steady --legs fixed $o --quiet)
  sm=$($bobsim simulate $sp --steady --legs moving $o --quiet)
  local fm fa fp mm ma mp legs
  fm=$(num "mean (mm)" <<<"$sf"); fa=$(num "amplitude (mm)" <<<"$sf"); fp=$(num "damper power (W)" <<<"$sf")
  mm=$(num "mean (mm)" <<<"$sm"); ma=$(num "amplitude (mm)" <<<"$sm"); mp=$(num "damper power (W)" <<<"$sm")
  legs=$(awk -v fm="$fm" -v fa="$fa" -v fp="$fp" -v mm="$mm" -v ma="$ma" -v mp="$mp" 'BEGIN {
    ok = mp < fp && mm < fm && ma < fa
    printf "%+.1f %%: %.4g against %.4g W, mean %.3f against %.3f mm, ampl. %.3f against %.3f mm: **%s**",
      100 * (mp / fp - 1), mp, fp, mm, fm, ma, fa, ok ? "yes" : "no" }')
  # the cadence trend (moving legs; the fixed legs' peak beside it)
  local cad
  cad=$($bobsim sweep $sp --steady $o --param cadence=58:110:27 --quiet 2>/dev/null |
    awk '($1 ~ /^[-0-9.]+$/ && ($2 == "fixed" || $2 == "moving")) && $3 == "failed" { bad++ }
      ($1 ~ /^[-0-9.]+$/ && ($2 == "fixed" || $2 == "moving")) && $3 != "failed" { if ($2 == "moving") { m[++n] = $6; r[n] = $1 } else { f[++k] = $6; q[k] = $1 } }
      END { mono = bad == 0; im = 1; ifx = 1
        for (i = 2; i <= n; i++) { if (m[i] >= m[i - 1]) mono = 0; if (m[i] > m[im]) im = i }
        for (i = 2; i <= k; i++) if (f[i] > f[ifx]) ifx = i
        printf "moving %.4g W at 58, %.4g W at 110 rpm, peak at %d rpm (fixed: %d rpm): **%s**",
          m[1], m[n], r[im], q[ifx], mono ? "yes" : "no" }' || true)
  # grade and torque, moving legs
  local gr tq
  # (a run that fails, e.g. one the shock's end stops stop, makes the statement fail)
  gr=$($bobsim sweep $sp --steady --legs moving $o --param grade=0:12:3 --quiet 2>/dev/null |
    awk '($1 ~ /^[-0-9.]+$/ && ($2 == "fixed" || $2 == "moving")) { p[++n] = $6; if ($3 == "failed") bad = $1 } END { c = (p[n] - p[1]) / p[2]
      if (bad != "") printf "the run at %s %% fails: **no**", bad
      else printf "%.4g to %.4g W (%+.1f %%): **%s**", p[1], p[n], 100 * c, (c < 0.1 && c > -0.1) ? "yes" : "no" }' || true)
  tq=$($bobsim sweep $sp --steady --legs moving $o --param torque=34:84:3 --quiet 2>/dev/null |
    awk '($1 ~ /^[-0-9.]+$/ && ($2 == "fixed" || $2 == "moving")) { p[++n] = $6; if ($3 == "failed") bad = $1 } END { r = p[n] / p[1]
      if (bad != "") printf "%.4g W at 34 N m; the run at %s N m fails: **no**", p[1], bad
      else printf "%.4g to %.4g W (x %.2f): **%s**", p[1], p[n], r, (r > 84 / 34) ? "yes" : "no" }' || true)
  local fails
  fails=$(grep -o '\*\*no\*\*' <<<"$legs $cad $gr $tq" | wc -l)
  printf '| %s / %s | %s | %s, anti-squat %s %% | %s mm, %s mm, %s deg, %s W | %s | %s | %s | %s | %s | %s | %s |\n' \
    "$gear" "$origin" "$params" "$lev" "$as" "$mean" "$amp" "$phc" "$pow" "$res" "$mode" \
    "$legs" "$cad" "$gr" "$tq" "$([ "$fails" -eq 0 ] && echo kept || echo "rejected ($fails)")"
}

cadence() { # GEAR ORIGIN PARAMS
  $bobsim sweep $sp --steady $(opts "$1" "$2" "$3") --param cadence=58:110:14 --quiet 2>/dev/null |
    awk '($1 ~ /^[-0-9.]+$/ && ($2 == "fixed" || $2 == "moving")) { if ($2 == "fixed") f[$1] = $6; else m[$1] = $6; r[$1] = 1 }
      END { for (c = 58; c <= 110; c += 4) if (c in r) printf "%d %s %s\n", c, f[c], m[c] }' || true
}

case "${1:-}" in
  --row) row "$2" "$3" "$4"; exit ;;
  --cadence) cadence "$2" "$3" "$4"; exit ;;
  "") ;;
  *) echo "usage: tools/identify.sh [--row|--cadence GEAR ORIGIN PARAMS]" >&2; exit 2 ;;
esac

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
combos=("relative top" "relative horizontal" "absolute top" "absolute horizontal")
# the four fits: one calibrate run over every combination (--gear both --theta-origin
# both), its starts the tasks of the ensemble driver, on IDENTIFY_NP MPI ranks (default 2,
# the machine's two cores) when calibrate is built with MPI and mpirun is there, else
# serially: the output is the same byte for byte
np=${IDENTIFY_NP:-2}
launch=()
if [ "$np" -gt 1 ] && command -v mpirun >/dev/null && $calibrate --help | grep -q "built with MPI: yes"; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  launch=(mpirun -np "$np" --oversubscribe)
fi
start=$(date +%s.%N)
${launch[@]+"${launch[@]}"} $calibrate $sp --gear both --theta-origin both --vars $vars --leverage 2.0:3.5 \
  --sag-follows-mount --starts $starts --max-evals $evals > "$tmp/fits.txt" 2>/dev/null
wall=$(awk -v s="$start" -v e="$(date +%s.%N)" 'BEGIN { printf "%.0f", e - s }')
cpu=$(awk -v hz="$(getconf CLK_TCK)" '{ printf "%.0f", ($16 + $17) / hz }' /proc/$$/stat)
echo "# fits: $wall s wall, $cpu s CPU (one calibrate run over the four combinations, ${launch[*]:-serial}; $(nproc) cores)"
echo "# fitted designs (calibrate's best for each combination):"
for c in "${combos[@]}"; do
  read -r g o <<<"$c"
  # the combination's block: its header, the study's line, then the best optimum
  params=$(awk -v want="gear $g, theta origin $o," '
    /^# calibrate / { on = index($0, want) > 0; n = 0 }
    on && !/^# / { for (i = 1; i <= NF; i++) if ($i ~ /=/) printf "%s%s", (k++ ? " " : ""), $i; exit }' "$tmp/fits.txt")
  echo "#   $g $o: $params"
  echo "$g $o|$params" >> "$tmp/params"
done
echo "| gear / origin | fitted parameters | leverage at sag | fixed legs: mean, amplitude, phase (crank), power | residuals: mean / ampl. / phase / power | mode, zeta | leg effect (moving against fixed) | cadence 58-110 rpm | grade 0-12 % | torque 34-84 N m | verdict (statements failed) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
while IFS='|' read -r c params; do
  read -r g o <<<"$c"
  row "$g" "$o" "$params"
  cadence "$g" "$o" "$params" > "$tmp/cadence-$g-$o"
done < "$tmp/params"
echo
echo "# cadence curves, damper power (W) on the steady state: fixed / moving legs"
printf '%-6s' rpm
for c in "${combos[@]}"; do printf ' %24s' "${c/ //}"; done
echo
for r in $(seq 58 4 110); do
  printf '%-6s' "$r"
  for c in "${combos[@]}"; do
    read -r g o <<<"$c"
    awk -v r="$r" '$1 == r { printf " %11s / %-10s", $2, $3 }' "$tmp/cadence-$g-$o"
  done
  echo
done
