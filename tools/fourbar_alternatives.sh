#!/usr/bin/env bash
# The four-bar's modelling choices that the study's Table 6 and Table 7 leave open, each
# run: variants of models/four_bar.yaml written into a temporary directory, every one on
# the periodic steady state with moving and with fixed legs (natural solver, the file's
# step), against the single-pivot bike's steady state under the same legs.
#   - the assembly branch: the tables give the lengths and which points each body joins,
#     not on which side of a line a triangle closes. The drawn positions choose it (the
#     assembly starts from them), so a branch is the drawing reflected: the rear triangle
#     with its axle (and the wheel) on the other side of the line 7-8 (the Horst pivot 7
#     above the axle instead of below), and the rocker with its shock eye 18 on the other
#     side of the line 17-8;
#   - the gear relation's reference body: the body the rear wheel's angle is measured
#     against (relative angles): the rear triangle that carries the axle (the file), the
#     chain stay, or the frame;
#   - the links' linear densities (rear triangle, chain stay, rocker): halved, doubled.
# The shock is the file's (not re-matched): each row shows what the choice alone does.
# Prints one markdown row per variant (docs/fidelity.md; tests/fidelity_doc.sh checks them).
#   bash tools/fourbar_alternatives.sh
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
bobsim=${BOBSIM:-build/tools/bobsim}
fb=models/four_bar.yaml sp=models/single_pivot.yaml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# reflect FILE P A B [FOLLOW...]: point P reflected across the line A-B of the drawing;
# the points FOLLOW move by P's shift (the bodies that hang on P)
reflect() {
  local f=$1 p=$2 a=$3 b=$4
  shift 4
  awk -v p="$p" -v a="$a" -v b="$b" -v follow="$*" '
    function key(s) { gsub(/[" :]/, "", s); return s }
    NR == FNR { if ($1 ~ /^"[0-9]+":$/) { k = key($1); l = $0; sub(/^[^[]*\[/, "", l)
                split(l, c, /[],]/); X[k] = c[1] + 0; Y[k] = c[2] + 0 }
                next }
    FNR == 1 { dx = X[b] - X[a]; dy = Y[b] - Y[a]
               t = ((X[p] - X[a]) * dx + (Y[p] - Y[a]) * dy) / (dx * dx + dy * dy)
               sx = 2 * (X[a] + t * dx - X[p]); sy = 2 * (Y[a] + t * dy - Y[p])
               n = split(p " " follow, mv, " "); for (i = 1; i <= n; i++) moved[mv[i]] = 1 }
    $1 ~ /^"[0-9]+":$/ && (key($1) in moved) { k = key($1)
      printf "  \"%s\": [%.6f, %.6f]\n", k, X[k] + sx, Y[k] + sy; next }
    { print }' "$f" "$f"
}

# the links' densities scaled by F
densities() {
  awk -v f="$1" '/^  rho_(rear_triangle|chain_stay|rocker): \{value: / {
      v = $0; sub(/.*value: /, "", v); sub(/,.*/, "", v)
      sub(/value: [0-9.]+/, "value: " v * f) } { print }' "$fb"
}

# the gear relation measured against body B
gear_body() {
  awk -v b="$1" '/^  - name: gear/ { g = 1 } g && /relative_to:/ { sub(/relative_to: [a-z_]+/, "relative_to: " b); g = 0 } { print }' "$fb"
}

power() { # MODEL LEGS: the steady damper power (W), or the failure's first words
  local out
  if out=$("$bobsim" simulate "$1" --steady --legs "$2" --quiet 2>&1); then
    awk '$1 == "damper" && $2 == "power" { print $4; exit }' <<<"$out"
  else
    echo "fails: $(grep -m1 'bobsim:' <<<"$out" | sed 's/^bobsim: [^:]*: //; s/ (.*//')"
  fi
}

spm=$(power "$sp" moving) spf=$(power "$sp" fixed)
cp "$fb" "$tmp/reference.yaml"
reflect "$fb" 5 7 8 4 6 >"$tmp/branch_triangle.yaml"
reflect "$fb" 18 17 8 >"$tmp/branch_rocker.yaml"
gear_body chain_stay >"$tmp/gear_chain_stay.yaml"
gear_body frame >"$tmp/gear_frame.yaml"
densities 0.5 >"$tmp/density_half.yaml"
densities 2 >"$tmp/density_double.yaml"
for v in branch_triangle branch_rocker gear_chain_stay gear_frame density_half density_double; do
  cmp -s "$fb" "$tmp/$v.yaml" && { echo "fourbar_alternatives.sh: variant $v is the file itself" >&2; exit 1; }
done
echo "| four-bar variant | what differs from models/four_bar.yaml | axle at sag (mm), anti-squat | moving legs (W) | / single pivot | fixed legs (W) | / single pivot |"
echo "|---|---|---|---|---|---|---|"
row() { # NAME TEXT
  local m f k
  m=$(power "$tmp/$1.yaml" moving)
  f=$(power "$tmp/$1.yaml" fixed)
  # the axle (frame-local) and anti-squat at the sag length 221.7 mm: the second of 5
  # positions over the stroke 194.2-230.9 mm is 221.725 mm
  k=$("$bobsim" kinematics "$tmp/$1.yaml" --points 5 2>/dev/null |
    awk 'NR > 2 && $1 ~ /^[0-9.]+$/ && ++n == 2 { printf "(%.0f, %.0f), %.1f %%", $3, $4, $8; exit }' || true)
  awk -v n="$1" -v t="$2" -v k="${k:--}" -v m="$m" -v f="$f" -v spm="$spm" -v spf="$spf" 'BEGIN {
    rm = (m ~ /^[0-9.]+$/) ? sprintf("%.4f", m / spm) : "-"
    rf = (f ~ /^[0-9.]+$/) ? sprintf("%.4f", f / spf) : "-"
    printf "| %s | %s | %s | %s | %s | %s | %s |\n", n, t, k, m, rm, f, rf }'
}
row reference "none (the study's Table 6 topology as drawn; gear against the rear triangle)"
row branch_triangle "rear triangle on its other branch: axle 5 reflected across the line 7-8 (Horst pivot above the axle)"
row branch_rocker "rocker on its other branch: shock eye 18 reflected across the line 17-8"
row gear_chain_stay "gear relation measured against the chain stay"
row gear_frame "gear relation measured against the frame"
row density_half "link densities halved (rear triangle, chain stay, rocker)"
row density_double "link densities doubled"
echo "single pivot (models/single_pivot.yaml): $spm W moving legs, $spf W fixed legs"
