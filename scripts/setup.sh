#!/usr/bin/env bash
# Set-up on a fresh Debian/Ubuntu machine: gfortran from apt (if missing),
# then a virtual environment .venv with sphchannel built by pip
# (meson-python compiles the Fortran core, the f2py extension and the
# sphchannel-fortran executable). The build is for this machine
# (-march=native: the CPU's vector instructions, AVX-512 where it has them;
# no fused multiply-add is formed, -ffp-contract=off, so the numbers are a
# portable build's; see the documentation, Results, Speed); SPHCHANNEL_PORTABLE=1 builds for
# any x86-64 instead. The extras: test (pytest and what the tests read
# with), dask (sweeps on a cluster), docs (the Sphinx site).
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
native="true"
if [ "${SPHCHANNEL_PORTABLE:-0}" = "1" ]; then native="false"; fi
echo "setup: building sphchannel into .venv (about a minute, native=$native)"
.venv/bin/python -m pip install -q ".[test,dask,docs]" -Csetup-args=-Dnative=$native
echo "setup: done; .venv/bin holds sphchannel and sphchannel-fortran"
