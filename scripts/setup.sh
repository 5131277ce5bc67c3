#!/usr/bin/env bash
# Set-up for a fresh Debian machine (run as root or with sudo): the system packages edmd needs
# (GSL, a C compiler, CMake) and a virtual environment .venv with pyedmd and its test and
# validation dependencies from PyPI. Safe to run again: it installs only what is missing.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

missing=()
dpkg -s libgsl-dev >/dev/null 2>&1 || missing+=(libgsl-dev)
# Random123's headers: the thermostat's counter-based generator (Philox4x32-10)
dpkg -s librandom123-dev >/dev/null 2>&1 || missing+=(librandom123-dev)
command -v cc >/dev/null 2>&1 || missing+=(gcc)
command -v make >/dev/null 2>&1 || missing+=(make)
command -v cmake >/dev/null 2>&1 || missing+=(cmake)
# for the viewer test: a virtual screen, xwd for its screenshot, the Tk libraries of ASE's GUI;
# clang and its libFuzzer runtime for tests/fuzz (libclang_rt.fuzzer-x86_64.a is in
# libclang-rt-14-dev on Debian 12, which libclang-rt-dev pulls in for the default clang; clang
# brings it only as a recommendation of libclang-common-14-dev, which --no-install-recommends
# below leaves out); valgrind for the memcheck run; the Vulkan loader and Mesa's software
# Vulkan driver (lavapipe, no GPU) for OVITO's renderers; Chromium, whose headless mode shows
# the documentation site to tests/python/test_docs.py
for pkg in xvfb x11-apps python3-tk clang libclang-rt-dev valgrind libvulkan1 mesa-vulkan-drivers \
           chromium; do
  dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg")
done
for extra in "$@"; do
  dpkg -s "$extra" >/dev/null 2>&1 || missing+=("$extra")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing system packages: ${missing[*]}"
  sudo=""
  [ "$(id -u)" = 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
fi

if [ ! -x .venv/bin/python ]; then
  echo "setup: creating the virtual environment .venv"
  python3 -m venv .venv
fi
stamp=.venv/.edmd-installed
# Reinstall pyedmd when any of its sources changed since the last install.
if [ ! -f "$stamp" ] || [ -n "$(find pyproject.toml CMakeLists.txt libedmd pyedmd -newer "$stamp" \
      -type f 2>/dev/null | head -n 1)" ]; then
  echo "setup: installing pyedmd into .venv"
  log=.venv/pip-install.log
  if ! { .venv/bin/python -m pip install --upgrade pip &&
         .venv/bin/python -m pip install ".[test,validation]"; } >"$log" 2>&1; then
    cat "$log"
    echo "setup: pip install failed (log above, also in $log)" >&2
    exit 1
  fi
  touch "$stamp"
fi
