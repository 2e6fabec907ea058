#!/usr/bin/env bash
# Installs the Debian packages bobsim needs (idempotent; run as root) and builds it.
# libgl-dev and libopengl-dev: Debian's MuJoCo CMake package (libmujoco-dev) asks for
# OpenGL's development files; without them CMake does not find MuJoCo and the mujoco
# engine is left out. The configure summary (which engines are built, and why one is
# not) is printed; the whole configure log is in build/configure.log.
set -euo pipefail
packages=(build-essential cmake pkg-config libode-dev libnlopt-dev liblapacke-dev
          libfyaml-dev libsuitesparse-dev gnuplot-nox libxml2-utils libmujoco-dev
          libgl-dev libopengl-dev libgsl-dev libopenmpi-dev openmpi-bin
          python3-dev python3-numpy python3-cffi python3-pytest python3-setuptools
          python3-wheel python3-pip python3-matplotlib python3-yaml)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
top=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$top/build"
if ! cmake -S "$top" -B "$top/build" -DCMAKE_BUILD_TYPE=Release > "$top/build/configure.log" 2>&1; then
  cat "$top/build/configure.log" >&2
  exit 1
fi
grep -E '^-- bobsim engines:' "$top/build/configure.log" | sed 's/^-- //'
cmake --build "$top/build" -j2
