#!/usr/bin/env bash
# Mutation testing: plants one small, realistic bug at a time (a mutant from the
# catalogue tools/mutants.txt), rebuilds, runs the CTest suite and records whether a test
# caught it ("killed", and by which tests) or not ("survived").
#
# The working tree is never touched: the tool keeps a scratch copy of the tree (tracked
# and untracked, not ignored, files) in build-mutate/src, builds it incrementally in
# build-mutate/build, mutates one file of the copy at a time and puts the pristine file
# back after each mutant (also on interruption, by a trap).
#
# Usage: tools/mutate.sh [MODE] [options]
#   --all            every mutant of the catalogue (default)
#   --only ID[,ID]   the named mutants
#   --match REGEX    the mutants whose id matches REGEX (e.g. '^opt-' for a layer)
#   --sample         the fixed CI sample (the catalogue's @sample line): every one of them
#                    must be killed, else the exit status is 1
#   --list           print the catalogue (id, file, description) and exit
#   --timeout S      per-test CTest timeout in seconds (default 60; a timeout is a kill)
#   --csv FILE       where the CSV goes (default build-mutate/mutants.csv)
#   --full-suite     run every test for every mutant (default: stop at the first failure)
#   --strict         exit 1 if any mutant survived (implied by --sample)
#   --exclude REGEX  leave out the tests whose names match REGEX (ctest -E), e.g. the slow
#                    input-robustness tests 'hostile|install' in a long campaign
#   --catalogue FILE another catalogue in the same format (default tools/mutants.txt;
#                    tools/mutants_blind.txt is the blind set, written from the code alone)
#   --no-first       ignore tools/mutate_first.txt (run each mutant's suite in CTest's order)
#   --no-baseline    do not run the unmutated suite first (only to go on with a campaign
#                    whose baseline passed on the same tree, e.g. with --only the mutants
#                    an interrupted run did not reach; the build is still checked)
# Order of a mutant's run: the tests that tools/mutate_first.txt names for the mutated file
# run first; only if they all pass does the rest of the suite run. The verdict is the
# whole suite's either way (a survivor has passed every test); the order only saves the
# wait behind the longest tests, which CTest starts first. Before the targeted tests only
# their own programs (and bobsim) are rebuilt; everything is rebuilt before the rest.
# Environment: BOB_MUTATE_DIR overrides build-mutate/ (the scratch copy and its build);
# BOB_MUTATE_CATALOGUE is the default of --catalogue.
#
# Catalogue format (tools/mutants.txt), one mutant per line, fields separated by '|'
# (the sed rule is last and may itself contain '|'):
#   ID|FILE|DESCRIPTION|SED-RULE
# The rule is a sed script applied to FILE; it must change the file (a rule that no
# longer matches is reported as NOT-APPLIED and fails the run, so the catalogue cannot
# rot silently). Lines starting with '#' are comments; '@sample ID ID ...' names the CI
# sample.
set -uo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
catalogue=${BOB_MUTATE_CATALOGUE:-$top/tools/mutants.txt}
work=${BOB_MUTATE_DIR:-$top/build-mutate}
first_map=$top/tools/mutate_first.txt
baseline=1 exclude="" mode=all only="" match="" timeout=60 csv="" stop=1 strict=0
while [ $# -gt 0 ]; do
  case $1 in
    --all) mode=all ;;
    --only) mode=only; only=${2:?--only needs a list}; shift ;;
    --match) mode=match; match=${2:?--match needs a regular expression}; shift ;;
    --sample) mode=sample; strict=1 ;;
    --list) mode=list ;;
    --timeout) timeout=${2:?}; shift ;;
    --csv) csv=${2:?}; shift ;;
    --full-suite) stop=0 ;;
    --strict) strict=1 ;;
    --exclude) exclude=${2:?--exclude needs a regular expression}; shift ;;
    --catalogue) catalogue=${2:?--catalogue needs a file}; shift ;;
    --no-first) first_map="" ;;
    --no-baseline) baseline=0 ;;
    -h|--help) sed -n '2,/^set -uo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "mutate.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
csv=${csv:-$work/mutants.csv}

# ---- the catalogue ----------------------------------------------------------------------
ids=() files=() descs=() rules=()
sample=""
while IFS= read -r line || [ -n "$line" ]; do
  case $line in
    ''|'#'*) continue ;;
    '@sample '*) sample=${line#@sample }; continue ;;
  esac
  id=${line%%|*}; rest=${line#*|}
  file=${rest%%|*}; rest=${rest#*|}
  desc=${rest%%|*}; rule=${rest#*|}
  if [ -z "$id" ] || [ -z "$file" ] || [ -z "$desc" ] || [ -z "$rule" ] || [ "$rule" = "$rest" ]; then
    echo "mutate.sh: $catalogue: malformed line: $line" >&2; exit 2
  fi
  for seen in "${ids[@]:-}"; do
    [ "$seen" = "$id" ] && { echo "mutate.sh: $catalogue: id '$id' twice" >&2; exit 2; }
  done
  ids+=("$id"); files+=("$file"); descs+=("$desc"); rules+=("$rule")
done <"$catalogue"

if [ "$mode" = list ]; then
  for i in "${!ids[@]}"; do printf '%-22s %-22s %s\n' "${ids[$i]}" "${files[$i]}" "${descs[$i]}"; done
  exit 0
fi

selected=()
for i in "${!ids[@]}"; do
  case $mode in
    all) selected+=("$i") ;;
    only) [[ ",$only," == *",${ids[$i]},"* ]] && selected+=("$i") ;;
    match) [[ ${ids[$i]} =~ $match ]] && selected+=("$i") ;;
    sample) [[ " $sample " == *" ${ids[$i]} "* ]] && selected+=("$i") ;;
  esac
done
if [ "$mode" = only ]; then
  for want in ${only//,/ }; do
    found=0
    for i in "${selected[@]:-}"; do [ -n "$i" ] && [ "${ids[$i]}" = "$want" ] && found=1; done
    [ $found = 1 ] || { echo "mutate.sh: no mutant '$want' in the catalogue" >&2; exit 2; }
  done
fi
[ ${#selected[@]} -gt 0 ] || { echo "mutate.sh: no mutant selected" >&2; exit 2; }

# ---- the scratch copy -------------------------------------------------------------------
src=$work/src bld=$work/build logs=$work/logs
mkdir -p "$src" "$bld" "$logs"
# copy what changed only, so that the build stays incremental
(cd "$top" && git ls-files -co --exclude-standard -z) |
  while IFS= read -r -d '' f; do
    [ -f "$top/$f" ] || continue
    if ! cmp -s "$top/$f" "$src/$f"; then
      mkdir -p "$(dirname "$src/$f")"
      cp -p "$top/$f" "$src/$f"
    fi
  done

pristine=$work/pristine
current=""
restore() {
  if [ -n "$current" ] && [ -f "$pristine" ]; then
    cp "$pristine" "$src/$current" && touch "$src/$current"
    current=""
  fi
}
trap 'restore' EXIT
trap 'restore; exit 130' INT TERM

build() { cmake --build "$bld" -j2 "${@:2}" >"$1" 2>&1; }
if [ ! -f "$bld/CMakeCache.txt" ]; then
  cmake -S "$src" -B "$bld" -DCMAKE_BUILD_TYPE=Release >"$logs/configure.log" 2>&1 ||
    { echo "mutate.sh: configure failed, see $logs/configure.log" >&2; exit 2; }
fi
t0=$(date +%s)
build "$logs/baseline-build.log" || { echo "mutate.sh: the unmutated tree does not build, see $logs/baseline-build.log" >&2; exit 2; }
excl=()
[ -n "$exclude" ] && excl=(-E "$exclude")
# (the unmutated suite may rerun a failed test once: a baseline is only the reference for the
# mutants, and one intermittent failure of tests/robust.sh, whose scratch directory vanished
# mid-run, has been seen and not yet explained; a mutant's run gets no rerun)
if [ $baseline = 1 ]; then
  (cd "$bld" && ctest -j2 --timeout "$timeout" --repeat until-pass:2 "${excl[@]}" \
     >"$logs/baseline-test.log" 2>&1) ||
    { echo "mutate.sh: the unmutated suite fails, see $logs/baseline-test.log" >&2; exit 2; }
fi

# ---- the mutants ------------------------------------------------------------------------
# suite LOG CTEST-ARGS...: one CTest run of the mutant into LOG; a run that ends without
# CTest's summary line (CTest itself stopped: seen once, cause not found) is run once
# more; status 1 when the second run has no summary either
suite() {
  local log=$1
  shift
  (cd "$bld" && ctest "${args[@]}" "$@" >"$log" 2>&1)
  grep -Eq '^[0-9]+% tests passed|^No tests were found' "$log" && return 0
  mv "$log" "$log.cut"
  (cd "$bld" && ctest "${args[@]}" "$@" >"$log" 2>&1)
  grep -Eq '^[0-9]+% tests passed|^No tests were found' "$log"
}
# first_tests FILE: the CTest regex of the tests to run first for a mutant of FILE
first_tests() {
  [ -n "$first_map" ] && [ -f "$first_map" ] || return 0
  local glob regex
  while IFS='|' read -r glob regex; do
    case $glob in ''|'#'*) continue ;; esac
    # shellcheck disable=SC2254
    case $1 in $glob) printf '%s' "$regex"; return 0 ;; esac
  done <"$first_map"
}
printf '%-22s %-9s %5s  %-30s %s\n' mutant result secs "killed by" description
echo "id,file,result,seconds,killed_by,description" >"$csv.tmp"
killed=0 survived=0 broken=0 bad=0 incompletes=0 survivors=""
for i in "${selected[@]}"; do
  id=${ids[$i]} file=${files[$i]} desc=${descs[$i]} rule=${rules[$i]}
  m0=$(date +%s)
  result="" by=""
  if [ ! -f "$src/$file" ]; then
    result=NOT-APPLIED by="no file $file"
  else
    cp "$src/$file" "$pristine"
    if ! sed -e "$rule" "$pristine" >"$work/mutated" 2>"$logs/$id.sed" || cmp -s "$pristine" "$work/mutated"; then
      result=NOT-APPLIED by="rule does not match"
    else
      current=$file
      cp "$work/mutated" "$src/$file"
      diff "$pristine" "$src/$file" >"$logs/$id.diff"
      first=$(first_tests "$file")
      # the targeted tests' own programs (test_NAME) and bobsim first, the rest after
      targets=(--target bobsim_cli)
      for t in $(printf '%s' "$first" | tr -d '^()$' | tr '|' ' '); do
        [[ $t == test_* ]] && targets+=("$t")
      done
      [ -n "$first" ] || targets=()
      if ! build "$logs/$id.build" "${targets[@]}"; then
        result=BUILD-FAILED
      else
        args=(-j2 --timeout "$timeout")
        [ $stop = 1 ] && args+=(--stop-on-failure)
        incomplete=0
        if [ -n "$first" ]; then
          # the targeted tests, then (if they all pass) the rest of the suite
          suite "$logs/$id.test" -R "$first" ${exclude:+-E "$exclude"} || incomplete=1
          if [ $incomplete = 0 ] && grep -q '100% tests passed' "$logs/$id.test"; then
            build "$logs/$id.build-rest" || echo "the whole tree does not build" >>"$logs/$id.test"
            rest="($first)${exclude:+|($exclude)}"
            suite "$logs/$id.rest" -E "$rest" || incomplete=1
            cat "$logs/$id.rest" >>"$logs/$id.test"
            grep -q '100% tests passed' "$logs/$id.rest" || sed -i 's/100% tests passed/(targeted tests passed)/' "$logs/$id.test"
          fi
        else
          suite "$logs/$id.test" "${excl[@]}" || incomplete=1
        fi
        by=$(sed -n 's/^ *[0-9]*\/[0-9]* Test *#[0-9]*: \([^ ]*\) .*\*\*\*\(Failed\|Timeout\|Exception\).*/\1/p; s/^ *[0-9]*\/[0-9]* Test *#[0-9]*: \([^ ]*\) .*\*\*\*Not Run.*/\1/p' "$logs/$id.test" | sort -u | tr '\n' ' ' | sed 's/ $//')
        grep -q '\*\*\*Timeout' "$logs/$id.test" && by="$by (timeout)"
        if grep -q '100% tests passed' "$logs/$id.test"; then result=survived; by=""; else result=killed; fi
        # a CTest run that ended without its summary twice (CTest itself stopped) is no
        # verdict, unless a test had already failed
        [ $incomplete = 1 ] && [ -z "$by" ] && result=INCOMPLETE by="CTest ended without a summary"
      fi
      restore
    fi
  fi
  secs=$(($(date +%s) - m0))
  case $result in
    killed) killed=$((killed + 1)) ;;
    survived) survived=$((survived + 1)); survivors="$survivors $id" ;;
    BUILD-FAILED) broken=$((broken + 1)) ;;
    INCOMPLETE) incompletes=$((incompletes + 1)) ;;
    *) bad=$((bad + 1)) ;;
  esac
  printf '%-22s %-9s %5d  %-30s %s\n' "$id" "$result" "$secs" "${by:--}" "$desc"
  printf '%s,%s,%s,%d,"%s","%s"\n' "$id" "$file" "$result" "$secs" "$by" "${desc//\"/\"\"}" >>"$csv.tmp"
done
mv "$csv.tmp" "$csv"
# the scratch build back to the pristine tree, so the next run starts from a green build
build "$logs/final-build.log" || true
total=$((killed + survived))
score=$(awk -v k=$killed -v t=$total 'BEGIN { printf "%.1f", t ? 100 * k / t : 0 }')
echo "mutants: ${#selected[@]} run, $killed killed, $survived survived, $broken did not build, $bad not applied, $incompletes without a verdict; score $score % of those that built ($(($(date +%s) - t0)) s)"
[ -n "$survivors" ] && echo "survivors:$survivors"
echo "CSV: $csv"
[ $bad -eq 0 ] && [ $incompletes -eq 0 ] || exit 2
if [ $strict = 1 ] && { [ $survived -gt 0 ] || [ $broken -gt 0 ]; }; then exit 1; fi
exit 0
