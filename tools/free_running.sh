#!/usr/bin/env bash
# The free-running study of docs/free-running.md: for the single pivot, the four-bar and
# the four-bar's optimum, the free-running steady state at a mean cadence of 84 rpm and
# the study's mean torque (the grade solved for), and the constrained model (the study's:
# a driven crank, a gear relation, the prescribed chain force; moving legs) at that same
# grade, cadence and torque. Prints the table of docs/free-running.md and draws both
# variants' shock displacement against crank angle.
#
#   tools/free_running.sh [DIR]     the plot into DIR (default out/img) as
#                                   free_running_d_theta.png
# Run after the build, from anywhere.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
into=${1:-out/img}
mkdir -p "$into"
b=./build/tools/bobsim
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
field() { grep -E "^$2 " "$1" | head -1 | awk '{print $NF}'; }
printf '| bike | variant | grade (%%) | damper power (W) | bob amplitude (mm) | mean d (mm) | speed fluctuation (%%) | cadence fluctuation (%%) | rider work in the damper (%%) | chain tension min to max (N) |\n'
printf '|---|---|---|---|---|---|---|---|---|---|\n'
for bike in single_pivot four_bar four_bar_optimum; do
  $b simulate "models/${bike}_free.yaml" --steady --cadence 84 --csv "$tmp/$bike-free.csv" \
    > "$tmp/$bike-free.txt" 2> "$tmp/$bike-free.err"
  f=$tmp/$bike-free.txt
  grade=$(field "$f" "grade \(%\)")
  tension=$(grep -E "^chain tension, range" "$f" | sed 's/.*) *//; s/ to / to /')
  printf '| %s | free-running | %.3f | %.3f | %.3f | %.3f | %.2f | %.2f | %.2f | %s |\n' "$bike" \
    "$grade" "$(field "$f" "damper power \(W\)")" "$(field "$f" "amplitude \(mm\)")" \
    "$(field "$f" "mean \(mm\)")" "$(field "$f" "speed fluctuation \(%\)")" \
    "$(field "$f" "cadence fluctuation \(%\)")" "$(field "$f" "rider's work lost in the damper \(%\)")" \
    "$tension"
  $b simulate "models/$bike.yaml" --steady --legs moving --grade "$grade" \
    --csv "$tmp/$bike-con.csv" > "$tmp/$bike-con.txt"
  c=$tmp/$bike-con.txt
  dp=$(grep -E "^damper power \(W\)" "$c" | awk '{print $4}')
  amp=$(grep -E "^amplitude \(mm\)" "$c" | awk '{print $3}')
  mean=$(grep -E "^mean \(mm\)" "$c" | awk '{print $3}')
  # the rider's mean power at 84 rpm: T0 x 2 pi 84 / 60 = 42 x 8.7965 W
  printf '| %s | constrained | %.3f | %.3f | %.3f | %.3f | 0 | 0 | %.2f | %s |\n' "$bike" "$grade" \
    "$dp" "$amp" "$mean" "$(awk -v p="$dp" 'BEGIN { printf "%.4f", 100 * p / (42 * 2 * 3.14159265358979 * 84 / 60) }')" \
    "prescribed, 0 to 1092.4"
  # d against crank angle: theta in [0, 360)
  awk -F, 'NR > 1 { t = $2; while (t < 0) t += 360; while (t >= 360) t -= 360; printf "%.4f %.6f\n", t, 1000 * $4 }' \
    "$tmp/$bike-free.csv" | sort -n > "$tmp/$bike-free.dat"
  awk -F, 'NR > 1 { t = $2; while (t >= 360) t -= 360; printf "%.4f %.6f\n", t, 1000 * $4 }' \
    "$tmp/$bike-con.csv" | sort -n > "$tmp/$bike-con.dat"
done
gnuplot <<GP
set terminal pngcairo size 900,560 font ',10'
set output "$tmp/plot.png"
set title "shock displacement, periodic revolution: 84 rpm, 42 N m, the free-running grade" noenhanced
set xlabel "crank angle theta (deg, 0: right crank horizontal and forward)"
set ylabel "d = s - s_{eq} (mm, + extension)"
set xrange [0:360]
set xtics 45
set grid
set key outside right top
plot "$tmp/single_pivot-con.dat" using 1:2 with lines lw 2 lc rgb "#d62728" title "single pivot, constrained", \
     "$tmp/single_pivot-free.dat" using 1:2 with lines lw 2 dt 2 lc rgb "#d62728" title "single pivot, free-running", \
     "$tmp/four_bar-con.dat" using 1:2 with lines lw 2 lc rgb "#1f77b4" title "four-bar, constrained", \
     "$tmp/four_bar-free.dat" using 1:2 with lines lw 2 dt 2 lc rgb "#1f77b4" title "four-bar, free-running", \
     "$tmp/four_bar_optimum-con.dat" using 1:2 with lines lw 2 lc rgb "#2ca02c" title "four-bar optimum, constrained", \
     "$tmp/four_bar_optimum-free.dat" using 1:2 with lines lw 2 dt 2 lc rgb "#2ca02c" title "four-bar optimum, free-running"
GP
mv "$tmp/plot.png" "$into/free_running_d_theta.png"
echo "wrote $into/free_running_d_theta.png" >&2
