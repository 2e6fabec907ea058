#!/usr/bin/env bash
# The pictures of docs/img/, remade by the commands the docs name beside them.
#
#   tools/plot_reference.sh FILE.png      the single-pivot bike's shock displacement against
#                                         crank angle over the last revolution (the study's
#                                         Figure 3), fixed and moving legs, on both engines
#                                         (natural coordinates and ODE, 1 ms)
#   tools/plot_reference.sh               every picture of docs/img/ (all 15), into out/img/
#   tools/plot_reference.sh --into DIR    every picture, into DIR; `--into docs/img` replaces
#                                         the committed ones (to be committed with the change
#                                         that moved them)
#
# Pictures with wall or CPU times on an axis (the engines' and the ODE comparison's
# speed-accuracy plots, the benchmarks' work-precision diagram) differ from run to run and
# machine to machine; the others are deterministic. The tables beside them (the
# benchmarks' CSV) go to out/, or to docs/ with --into
# docs/img. Run after the build, from anywhere.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
all=0 into=out/img target=
case "${1:-}" in
  "") all=1 ;;
  --into) [ -n "${2:-}" ] || { echo "plot_reference.sh: --into needs a directory" >&2; exit 2; }
          all=1 into=${2%/} ;;
  -*) echo "usage: tools/plot_reference.sh [FILE.png | --into DIR]" >&2; exit 2 ;;
  *) target=$1 ;;
esac
[ "$all" -eq 1 ] && target=$into/single_pivot_d_theta.png
mkdir -p "$(dirname "$target")" out
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for legs in fixed moving; do
  for be in natural ode; do
    ./build/tools/bobsim simulate models/single_pivot.yaml --legs "$legs" --backend "$be" \
      --dt 0.001 --csv "$tmp/$legs-$be.csv" >/dev/null
    # last of 4 revolutions: theta in [1080, 1440) deg
    awk -F, 'NR > 1 && $2 >= 1080 && $2 < 1440 { printf "%.4f %.6f\n", $2 - 1080, 1000 * $4 }' \
      "$tmp/$legs-$be.csv" > "$tmp/$legs-$be.dat"
  done
done
gnuplot <<GP
set terminal pngcairo size 900,520 font ',10'
set output "$tmp/plot.png"
set title "models/single_pivot.yaml: shock displacement over the last crank revolution (4 from equilibrium)" noenhanced
set xlabel "crank angle theta (deg; 0 where the model's theta_origin puts it: the reference bike's right crank horizontal and forward)"
set ylabel "d = s - s_{eq} (mm, + extension)"
set xrange [0:360]
set xtics 45
set grid
set key outside right top
plot "$tmp/fixed-natural.dat" using 1:2 with lines lw 3 lc rgb "#1f77b4" title "fixed legs, natural", \
     "$tmp/fixed-ode.dat" using 1:2 with lines lw 1 dt 2 lc rgb "black" title "fixed legs, ODE", \
     "$tmp/moving-natural.dat" using 1:2 with lines lw 3 lc rgb "#d62728" title "moving legs, natural", \
     "$tmp/moving-ode.dat" using 1:2 with lines lw 1 dt 2 lc rgb "#444444" title "moving legs, ODE"
GP
mv "$tmp/plot.png" "$target"
echo "wrote $target"
[ "$all" -eq 1 ] || exit 0
# the other pictures, each by the command its doc names; the tables beside them go to
# docs/ with --into docs/img, else to out/
data=out
[ "$into" = docs/img ] && data=docs
b=./build/tools/bobsim
bash tools/sweeps.sh "$into" > /dev/null                          # results.md: sweep_*.png
$b kinematics models/single_pivot.yaml --plot "$into/single_pivot_kinematics.png" > /dev/null
$b kinematics models/four_bar.yaml --plot "$into/four_bar_kinematics.png" > /dev/null
$b kinematics models/four_bar_optimum.yaml --plot "$into/four_bar_opt_kinematics.png" > /dev/null
$b kinematics models/four_bar.yaml --vs models/four_bar_optimum.yaml \
  --plot "$into/four_bar_vs_optimum_kinematics.png" > /dev/null
bash tools/free_running.sh "$into" > /dev/null 2>&1             # free-running.md: free_running_d_theta.png
$b draw models/single_pivot.yaml --out "$into/single_pivot_drawing.png" > /dev/null
$b draw models/four_bar_optimum.yaml --vs models/four_bar.yaml \
  --out "$into/four_bar_optimum_vs_initial.png" > /dev/null
$b modes models/single_pivot.yaml --frf 40:130:91 --plot "$into/single_pivot_frf.png" > /dev/null
$b compare models/single_pivot.yaml --legs moving --plot "$into/ode-compare-moving.png" > /dev/null
$b compare models/single_pivot.yaml --legs moving --backends natural,ode,mujoco \
  --dt 0.002,0.001,0.0005,0.00025,0.000125 --plot "$into/engines-compare-moving.png" > /dev/null
$b benchmark A01 A02 A03 --backend natural,ali3p,ali3p4,ode,mujoco --csv "$data/benchmarks_work_precision.csv" \
  --plot "$into/benchmarks_work_precision.png" > /dev/null
$b optimize models/four_bar.yaml --out "$tmp/o.yaml" --quiet --plot "$into/four_bar_history.png" > /dev/null
n=$(for f in docs/img/*.png; do [ -e "$into/$(basename "$f")" ] && echo; done | wc -l)
echo "remade $n of the $(ls docs/img/*.png | wc -l) pictures of docs/img/ into $into/"
