#!/usr/bin/env bash
# The content of bobsim's outputs against the states, the model and geometry:
# - simulate --states on the two-mass chain (released 50 mm off its rest position): each
#   spring's length, force k (L - L0) + c L', damper power c L'^2, and the kinetic and
#   potential energies, recomputed from the same row's point columns and the model's
#   numbers, to 1e-6 of their scale;
# - kinematics --csv: every column of the printed table equals its CSV column by name
#   (mm and m, N/mm and N/m), to the table's last digit;
# - draw: the data the picture is drawn from (the gnuplot script, caught by a gnuplot in
#   front of the real one) and the SVG itself: the double pendulum's joints are exactly O
#   and P1 (the points two bodies share or fixed); on the single-pivot bike every wheel is
#   a closed circle of its radius about its hub, every three-point body a closed
#   triangle, the chain's upper run touches ring and cog at right angles to their radii,
#   the circles' radii are in the ratio of the teeth (38 / 14 as pitch circles), the
#   anti-squat line runs from the rear contact patch through the intersection of the
#   chain line with the line from the rear axle to the instant centre; the SVG is
#   well-formed and holds as many polylines as the script draws blocks;
# - optimize from a design whose stroke assembles only in part: the output names the
#   reason, and every such row of the history is infeasible with the reason as its message.
#   tests/outputs.sh BOBSIM
set -u
bobsim=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

# ---- simulate --states ----
sed -e 's/^  P1: \[0.5, 0\]/  P1: [0.55, 0]/' -e 's/^  Q1: \[0.6, 0\]/  Q1: [0.65, 0]/' \
    tests/models/two_mass_chain.yaml > "$tmp/chain.yaml"
echo "start: assembled" >> "$tmp/chain.yaml"
"$bobsim" simulate "$tmp/chain.yaml" --duration 0.3 --dt 1e-3 --states "$tmp/s.csv" > /dev/null \
  && ok || bad "simulate --states on the chain"
awk -F, '
NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; need = "P1_x_m P1_vx_m_s Q1_x_m Q1_vx_m_s P2_x_m P2_vx_m_s A_x_m spring1_length_m spring1_force_N spring1_power_W spring2_length_m spring2_force_N spring2_power_W kinetic_J potential_J"
          n = split(need, w, " "); for (i = 1; i <= n; i++) if (!(w[i] in col)) { print "no column " w[i]; bad = 1 } next }
{ l1 = $col["P1_x_m"] - $col["A_x_m"]; r1 = $col["P1_vx_m_s"]
  l2 = $col["P2_x_m"] - $col["Q1_x_m"]; r2 = $col["P2_vx_m_s"] - $col["Q1_vx_m_s"]
  chk("spring1 length", $col["spring1_length_m"], l1, 1)
  chk("spring1 force", $col["spring1_force_N"], 3000 * (l1 - 0.5) + 4 * r1, 150)
  chk("spring1 power", $col["spring1_power_W"], 4 * r1 * r1, 10)
  chk("spring2 length", $col["spring2_length_m"], l2, 1)
  chk("spring2 force", $col["spring2_force_N"], 1500 * (l2 - 0.4) + 12 * r2, 150)
  chk("spring2 power", $col["spring2_power_W"], 12 * r2 * r2, 10)
  chk("kinetic energy", $col["kinetic_J"], 0.5 * 2 * r1 * r1 + 0.5 * 1 * $col["P2_vx_m_s"] ^ 2, 4)
  chk("potential energy", $col["potential_J"], 0.5 * 3000 * (l1 - 0.5) ^ 2 + 0.5 * 1500 * (l2 - 0.4) ^ 2, 4)
  rows++ }
function chk(what, got, want, scale) { d = got - want; if (d < 0) d = -d; if (d > 1e-6 * scale) { if (nbad++ < 5) printf "row %d: %s %.9g, recomputed %.9g\n", NR, what, got, want } }
END { if (rows < 300) { print "only " rows " rows"; nbad++ } exit (nbad > 0 || bad) }' "$tmp/s.csv" \
  && ok || bad "--states spring columns and energies"

# ---- kinematics --csv against its table ----
"$bobsim" kinematics models/validation/pivot_bike.yaml --csv "$tmp/k.csv" > "$tmp/k.txt" \
  && ok || bad "kinematics --csv"
awk -F, 'FNR == NR { if (FNR == 1) for (i = 1; i <= NF; i++) csv[$i] = i; else for (i = 1; i <= NF; i++) v[FNR - 1, i] = $i; nc = FNR - 1; next }
BEGIN { split("s_mm:s_m:1e3 travel_mm:travel_m:1e3 axle_x_mm:axle_x_m:1e3 axle_y_mm:axle_y_m:1e3 leverage:leverage:1 ic_x_mm:ic_x_m:1e3 ic_y_mm:ic_y_m:1e3 antisquat%:anti_squat_pct:1 antirise%:anti_rise_pct:1 growth_mm:chain_growth_m:1e3 kick_deg:kickback_deg:1 rate_N/mm:wheel_rate_N_per_m:1e-3", pairs, " ")
        for (k in pairs) { split(pairs[k], p, ":"); to[p[1]] = p[2]; factor[p[1]] = p[3] } }
/^#/ { next }
!head { head = 1; FS = " "; $0 = $0; for (i = 1; i <= NF; i++) name[i] = $i; nt = NF; next }
NF == 0 { next }
{ FS = " "; $0 = $0; n++
  for (i = 1; i <= nt; i++) {
    if (!(name[i] in to) || !(to[name[i]] in csv)) { if (!warned[i]++) { print "table column " name[i] " has no CSV column"; nbad++ } continue }
    dec = index($i, ".") ? length($i) - index($i, ".") : 0; tol = 0.51 * 10 ^ -dec
    d = $i - factor[name[i]] * v[n, csv[to[name[i]]]]; if (d < 0) d = -d
    if (d > tol && nbad++ < 5) printf "row %d: %s %s in the table, %s in the CSV\n", n, name[i], $i, v[n, csv[to[name[i]]]] } }
END { if (n < 10 || n != nc) { print n " table rows, " nc " CSV rows"; nbad++ } exit nbad > 0 }' "$tmp/k.csv" "$tmp/k.txt" \
  && ok || bad "kinematics CSV against the table"

# ---- draw: the script's data and the SVG ----
real=$(command -v gnuplot)
mkdir "$tmp/bin"
printf '#!/bin/sh\ntee "$BOB_GP_LOG" | exec "%s"\n' "$real" > "$tmp/bin/gnuplot"
chmod +x "$tmp/bin/gnuplot"
draw() { PATH="$tmp/bin:$PATH" BOB_GP_LOG="$tmp/$2.gp" "$bobsim" draw "$1" --out "$tmp/$2.svg" > /dev/null; }
block() { awk -v b="\$$2 << EOD" '$0 == b { f = 1; next } /^EOD/ { f = 0 } f' "$1"; }
draw tests/models/double_pendulum.yaml dp && ok || bad "draw the double pendulum"
[ "$(block "$tmp/dp.gp" joints | tr '\n' ' ')" = "0.000000 0.000000 1.000000 0.000000 " ] && ok \
  || bad "double pendulum joints: $(block "$tmp/dp.gp" joints | tr '\n' ' ')"
draw models/single_pivot.yaml sp && ok || bad "draw the bike"
xmllint --noout "$tmp/sp.svg" 2> /dev/null && ok || bad "the bike's SVG is not well-formed"
# wheels: closed circles of one radius about their centre (the mean of antipodes)
block "$tmp/sp.gp" wheels | awk 'BEGIN { n = 0 }
NF == 0 { done(); next } { x[n] = $1; y[n] = $2; n++ } END { done(); exit (w != 2 || nbad) }
function done() { if (!n) return; w++; cx = (x[0] + x[36]) / 2; cy = (y[0] + y[36]) / 2
  r = sqrt((x[0] - cx) ^ 2 + (y[0] - cy) ^ 2)
  if (n != 73 || (x[0] - x[72]) ^ 2 + (y[0] - y[72]) ^ 2 > 1e-12) { nbad++; print "wheel " w " not closed: " n " points" }
  for (k = 0; k < n; k++) { d = sqrt((x[k] - cx) ^ 2 + (y[k] - cy) ^ 2) - r; if (d > 2e-6 || d < -2e-6) { nbad++; print "wheel " w " point " k " off the circle"; break } }
  if (r < 0.25 || r > 0.4) { nbad++; print "wheel radius " r }
  n = 0 }' && ok || bad "wheels"
# three-point bodies: closed triangles (4 rows, first = last)
block "$tmp/sp.gp" bodies | awk 'BEGIN { n = 0 }
NF == 0 { done(); next } { x[n] = $1; y[n] = $2; n++ } END { done(); exit (tri < 1 || nbad) }
function done() { if (n == 4) { tri++; if (x[0] != x[3] || y[0] != y[3]) { nbad++; print "triangle not closed" } }
  else if (n != 2 && n != 0) { nbad++; print "a body block of " n " rows" } n = 0 }' && ok || bad "bodies"
# chain: tangent line, ring circle, cog circle; the anti-squat line
block "$tmp/sp.gp" chain > "$tmp/chain.txt"
block "$tmp/sp.gp" ic > "$tmp/ic.txt"
block "$tmp/sp.gp" antisquat > "$tmp/as.txt"
block "$tmp/sp.gp" wheels | awk 'NF == 0 { print sx / n, sy / n; sx = sy = n = 0; next } n < 72 { sx += $1; sy += $2; n++ }' > "$tmp/hubs.txt"
awk -v ic="$(cat "$tmp/ic.txt")" -v hubs="$(tr '\n' ' ' < "$tmp/hubs.txt")" -v as="$(tr '\n' ' ' < "$tmp/as.txt")" 'BEGIN { n = 0; blk = 0 }
NF == 0 { blk++; n = 0; next }
{ X[blk, n] = $1; Y[blk, n] = $2; n++; N[blk] = n }
END {
  # circles: centre from antipodes (j and j + 24 of 49), radius
  for (b = 1; b <= 2; b++) { cx[b] = (X[b, 0] + X[b, 24]) / 2; cy[b] = (Y[b, 0] + Y[b, 24]) / 2
    r[b] = sqrt((X[b, 0] - cx[b]) ^ 2 + (Y[b, 0] - cy[b]) ^ 2) }
  ratio = r[1] / r[2]; want = sin(3.14159265358979 / 14) / sin(3.14159265358979 / 38)
  if (ratio / want - 1 > 1e-4 || ratio / want - 1 < -1e-4) { print "ring / cog radius " ratio ", teeth give " want; bad++ }
  tx = X[0, 1] - X[0, 0]; ty = Y[0, 1] - Y[0, 0]; tl = sqrt(tx * tx + ty * ty)
  for (e = 0; e < 2; e++) { b = e + 1; dx = X[0, e] - cx[b]; dy = Y[0, e] - cy[b]
    if (sqrt(dx * dx + dy * dy) / r[b] - 1 > 1e-4 || sqrt(dx * dx + dy * dy) / r[b] - 1 < -1e-4) { print "tangent point " e " off its circle"; bad++ }
    if ((dx * tx + dy * ty) / (tl * r[b]) > 1e-4 || (dx * tx + dy * ty) / (tl * r[b]) < -1e-4) { print "chain not tangent at " e; bad++ } }
  split(ic, I, " "); split(hubs, H, " "); split(as, A, " ")
  rx = H[1] < H[3] ? H[1] : H[3]; ry = H[1] < H[3] ? H[2] : H[4]; fx = H[1] < H[3] ? H[3] : H[1]
  # X = the chain line and the line rear axle -> instant centre
  ax = X[0, 0]; ay = Y[0, 0]; ux = tx; uy = ty; vx = I[1] - rx; vy = I[2] - ry
  den = ux * vy - uy * vx; s = ((rx - ax) * vy - (ry - ay) * vx) / den
  px = ax + s * ux; py = ay + s * uy
  # the anti-squat line: from (rear axle x, 0) through X, at the front axle x
  h = py / (px - rx) * (fx - rx)
  if ((A[1] - rx) ^ 2 > 1e-10 || A[2] != 0 || (A[3] - fx) ^ 2 > 1e-10) { print "anti-squat line ends " as; bad++ }
  if ((A[4] - h) ^ 2 > 1e-6 * (1 + h * h)) { print "anti-squat line height " A[4] ", through the force centre " h; bad++ }
  exit bad > 0 }' "$tmp/chain.txt" && ok || bad "chain and anti-squat line"
# the SVG draws a polyline per block of the script
blocks=$(awk '/<< EOD/ { f = 1; started = 0; next } /^EOD/ { if (started) b++; f = 0 } f && NF == 0 { if (started) b++; started = 0; next } f { started = 1 } END { print b }' "$tmp/sp.gp")
paths=$(grep -c '<path' "$tmp/sp.svg")
[ "$paths" -ge "$blocks" ] && ok || bad "SVG: $paths paths for $blocks drawn blocks"

# ---- optimize: a stroke that assembles only in part, in the output and the history ----
# the pivot bike with its pivot at 80 mm and the stroke's compressed end at 66 mm: the
# shock's shortest length there is |PE2| - |PE1| = 67.7 mm (tests/test_optimize.c), so
# the start assembles at sag but not at the first of the 21 sweep lengths
sed -e 's/pivot_height: {value: 0.12,/pivot_height: {value: 0.08,/' \
    -e 's/shock_length_min: {value: 0.140,/shock_length_min: {value: 0.066,/' \
    models/validation/pivot_bike.yaml > "$tmp/partial.yaml"
"$bobsim" optimize "$tmp/partial.yaml" --vars pivot_height --revolutions 2 --max-evals 60 --quiet \
  --out "$tmp/partial_opt.yaml" --history "$tmp/partial.csv" > "$tmp/partial.txt" \
  && ok || bad "optimize from a partly assembling stroke"
grep -q '^# the initial design: stroke_assembles: the linkage does not assemble at 1 of 21 shock lengths' \
  "$tmp/partial.txt" && ok || bad "optimize does not say why the start is infeasible"
grep -Eq '^stroke_assembles +0\.04762 +0 +ok$' "$tmp/partial.txt" && ok \
  || bad "optimize's table: stroke_assembles 1/21 at the start, 0 at the optimum"
# every history row: infeasible with the message exactly when stroke_assembles > 0
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
{ v = $col["stroke_assembles"]; msg = $0; sub(/^[^"]*"/, "", msg)
  if (v > 0) { part++; if ($col["feasible"] != 0 || msg !~ /^stroke_assembles: the linkage does not assemble at [0-9]+ of 21 shock lengths/) { print "row " NR ": " $0; bad++ } }
  else if (msg ~ /stroke_assembles/) { print "row " NR ": message without the violation"; bad++ }
  if (NR == 2 && (v + 0 != 0.047619 || $col["pivot_height"] != 0.08)) { print "first row " $0; bad++ } }
END { if (!part) { print "no partly assembling row"; bad++ } exit bad > 0 }' "$tmp/partial.csv" \
  && ok || bad "optimize history: partly assembling designs infeasible, with the reason"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
