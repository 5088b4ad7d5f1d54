#!/usr/bin/env bash
# Set-up on a fresh Debian/Ubuntu machine: gfortran from apt (if missing),
# then a virtual environment .venv with sphchannel built by pip
# (meson-python compiles the Fortran core, the f2py extension and the
# sphchannel-fortran executable).
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v gfortran >/dev/null 2>&1; then
  echo "setup: installing gfortran from apt"
  if [ "$(id -u)" -eq 0 ]; then sudo=""; else sudo="sudo"; fi
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq gfortran >/dev/null
fi

if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
.venv/bin/python -m pip install -q --upgrade pip
echo "setup: building sphchannel into .venv (about 30 s)"
.venv/bin/python -m pip install -q ".[test]"
echo "setup: done; .venv/bin holds sphchannel and sphchannel-fortran"
