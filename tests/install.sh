#!/usr/bin/env bash
# The library as a user gets it: `cmake --install` into a temporary prefix, then the
# example examples/steady_power.c built against that install twice, through pkg-config and
# through CMake's find_package(bobsim), and run on the reference bike; both must print the
# damper power the bobsim command prints for the same run. The same for the C++ example
# examples/cadence_sweep.cpp (c++ with pkg-config, and CMake).
#   tests/install.sh BUILD_DIR BOBSIM
set -u
build=$1 bobsim=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log" 2>&1 || bad "cmake --install: $(tail -3 "$tmp/install.log")"
for f in include/bobsim/bobsim.h share/bobsim/models/single_pivot.yaml bin/bobsim \
         share/doc/bobsim/README.md share/doc/bobsim/LICENSE share/doc/bobsim/CHANGELOG.md \
         share/doc/bobsim/examples/steady_power.c share/doc/bobsim/examples/cadence_sweep.cpp \
         share/doc/bobsim/examples/CMakeLists.txt; do
  [ -e "$tmp/prefix/$f" ] && ok || bad "not installed: $f"
done
# every docs/ and examples/ path the installed README names exists beside it, as it does
# beside the README in the sources (a path missing from the sources too is the README's
# own error, and fails as well)
doc=$tmp/prefix/share/doc/bobsim
for f in $(grep -oE '`(docs|examples)/[^` ]*`' "$doc/README.md" 2>/dev/null | tr -d '`' | sort -u); do
  if [ ! -e "$f" ]; then bad "README.md names $f, which the sources do not have"; continue; fi
  [ -e "$doc/$f" ] && ok || bad "the installed README names $f, not in $doc"
done
# the installed command: its version, and its named benchmark problems found from a
# directory outside the source tree (as validate's models are)
version=$(awk '/^project\(bobsim VERSION/ { print $3 }' CMakeLists.txt)
got=$("$tmp/prefix/bin/bobsim" --version 2>&1 | head -1)
[ "$got" = "bobsim $version" ] && ok || bad "bobsim --version: '$got', CMakeLists.txt says $version"
hdr=$(awk '/#define BOBSIM_VERSION_(MAJOR|MINOR|PATCH)/ { v = v (v == "" ? "" : ".") $3 } END { print v }' include/bobsim/bobsim.h)
[ "$hdr" = "$version" ] && ok || bad "bobsim.h's BOBSIM_VERSION_* give $hdr, CMakeLists.txt $version"
out=$(cd "$tmp" && "$tmp/prefix/bin/bobsim" benchmark A01 --backend natural --dt 0.01 2>&1)
[ $? -eq 0 ] && grep -q '^natural ' <<<"$out" && ok || bad "installed benchmark A01 from $tmp: $out"
# the engine modules (when built so) are installed and found from the installed command
if [ -n "$(find "$(dirname "$bobsim")/.." -name 'bobsim-ode.so' 2>/dev/null | head -1)" ]; then
  mod=$(find "$tmp/prefix" -name 'bobsim-ode.so' | head -1)
  [ -n "$mod" ] && ok || bad "the ODE module is not installed"
  want_ode=$("$bobsim" simulate models/single_pivot.yaml --backend ode --revolutions 1 2>&1 |
    awk '/^damper power/ { print $4; exit }')
  got_ode=$(cd "$tmp" && env -u BOBSIM_MODULE_DIR "$tmp/prefix/bin/bobsim" simulate \
    "$tmp/prefix/share/bobsim/models/single_pivot.yaml" --backend ode --revolutions 1 2>&1 |
    awk '/^damper power/ { print $4; exit }')
  [ -n "$got_ode" ] && [ "$got_ode" = "$want_ode" ] && ok ||
    bad "installed bobsim on ODE: '$got_ode' W, the build's $want_ode W"
fi
lib=$(find "$tmp/prefix" -name 'libbobsim.so.*.*.*' | head -1)
[ -n "$lib" ] && ok || bad "no versioned shared library"
soname=$(objdump -p "$lib" 2>/dev/null | awk '/SONAME/ { print $2 }')
[ "$soname" = "libbobsim.so.0.2" ] && ok || bad "soname '$soname'"
libdir=$(dirname "$lib")
pc=$(find "$tmp/prefix" -name bobsim.pc | head -1)
[ -n "$pc" ] && ok || bad "no bobsim.pc"
expected=$("$bobsim" simulate models/single_pivot.yaml --legs moving --steady 2>/dev/null |
  awk '/^damper power/ { print $4; exit }')
# pkg-config
flags=$(PKG_CONFIG_PATH=$(dirname "$pc") pkg-config --cflags --libs bobsim 2>&1) || bad "pkg-config: $flags"
cc examples/steady_power.c $flags -o "$tmp/ex_pc" 2> "$tmp/cc.log" && ok || bad "cc: $(head -5 "$tmp/cc.log")"
out=$(LD_LIBRARY_PATH=$libdir "$tmp/ex_pc" "$tmp/prefix/share/bobsim/models/single_pivot.yaml" 2>&1)
got=$(awk '/steady state/ { print $5; exit }' <<<"$out")
[ -n "$got" ] && [ "$got" = "$expected" ] && ok || bad "pkg-config build prints '$out', bobsim $expected W"
# a program built with the rpath of the prefix runs without LD_LIBRARY_PATH (docs/api.md)
pclibdir=$(PKG_CONFIG_PATH=$(dirname "$pc") pkg-config --variable=libdir bobsim)
cc examples/steady_power.c $flags -Wl,-rpath,"$pclibdir" -o "$tmp/ex_rpath" 2> "$tmp/cc.log" && ok ||
  bad "cc with rpath: $(head -5 "$tmp/cc.log")"
out=$(env -u LD_LIBRARY_PATH "$tmp/ex_rpath" "$tmp/prefix/share/bobsim/models/single_pivot.yaml" 2>&1)
got=$(awk '/steady state/ { print $5; exit }' <<<"$out")
[ -n "$got" ] && [ "$got" = "$expected" ] && ok || bad "rpath build prints '$out', bobsim $expected W"
# C++ through pkg-config, exactly as a C++ user would (the headers' extern "C" guards)
c++ -std=c++17 examples/cadence_sweep.cpp $flags -o "$tmp/ex_cxx" 2> "$tmp/cxx.log" && ok ||
  bad "c++: $(grep -m3 -E 'error|undefined' "$tmp/cxx.log")"
want=$("$bobsim" simulate models/single_pivot.yaml --legs moving --cadence 75 2>/dev/null |
  awk '/^damper power/ { print $4; exit }')
out=$(LD_LIBRARY_PATH=$libdir "$tmp/ex_cxx" "$tmp/prefix/share/bobsim/models/single_pivot.yaml" 75 2>&1)
got=$(awk '/^cadence 75.0 rpm:/ { print $6; exit }' <<<"$out")
[ -n "$got" ] && [ "$got" = "$want" ] && ok || bad "C++ pkg-config build prints '$out', bobsim $want W"
# CMake
cmake -S examples -B "$tmp/exbuild" -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/cm.log" 2>&1 &&
  cmake --build "$tmp/exbuild" > "$tmp/cb.log" 2>&1 && ok || bad "CMake build: $(tail -5 "$tmp/cm.log" "$tmp/cb.log")"
out=$("$tmp/exbuild/steady_power" "$tmp/prefix/share/bobsim/models/single_pivot.yaml" 2>&1)
got=$(awk '/steady state/ { print $5; exit }' <<<"$out")
[ -n "$got" ] && [ "$got" = "$expected" ] && ok || bad "CMake build prints '$out', bobsim $expected W"
out=$("$tmp/exbuild/cadence_sweep" "$tmp/prefix/share/bobsim/models/single_pivot.yaml" 75 2>&1)
got=$(awk '/^cadence 75.0 rpm:/ { print $6; exit }' <<<"$out")
[ -n "$got" ] && [ "$got" = "$want" ] && ok || bad "C++ CMake build prints '$out', bobsim $want W"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
