#!/usr/bin/env bash
# Installs what the tests need and runs every suite: the C++ unit tests and the example against the
# installed package (ctest), then the Python tests (pytest). Run from anywhere:
#   bash scripts/run-tests.sh
# Uses the python3 on PATH (a virtual environment if one is active). Needs GoogleTest: Debian's
# libgtest-dev is installed with apt-get when missing and we are root.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
JOBS=${JOBS:-2}

have_gtest() {  # Debian's libgtest-dev in either of its layouts
  local f
  for f in /usr/lib/*/cmake/GTest/GTestConfig.cmake /usr/lib/cmake/GTest/GTestConfig.cmake; do
    [ -f "$f" ] && return 0
  done
  return 1
}
if ! have_gtest; then
  if [ "$(id -u)" = 0 ]; then
    echo "== installing GoogleTest (libgtest-dev)"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libgtest-dev >/dev/null
  else
    echo "GoogleTest is missing: apt-get install libgtest-dev (as root), then run again" >&2
    exit 1
  fi
fi

echo "== pip install .[test,sweep,robots,sim,planners] (builds the extension)"
"$PY" -m pip install --quiet --upgrade pip
"$PY" -m pip install --quiet ".[test,sweep,robots,sim,planners]" cmeel-eigen

echo "== C++: configure, build, ctest"
# Eigen: a system libeigen3-dev if present, otherwise the cmeel-eigen wheel in this Python's site-packages.
SITE=$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
cmake -S . -B build/ctest -DCMAKE_BUILD_TYPE=Release -DCMLARM_BUILD_TESTS=ON -DCMLARM_BUILD_EXAMPLES=ON \
  -DCMLARM_WERROR=ON -DCMAKE_PREFIX_PATH="$SITE" >/dev/null
cmake --build build/ctest -j "$JOBS"
ctest --test-dir build/ctest --output-on-failure -j "$JOBS"

echo "== C++: the README's quick start, as it stands (scripts/cpp-quickstart.sh)"
PYTHON="$PY" bash scripts/cpp-quickstart.sh

echo "== Python: pytest"
# Run from outside the source tree so that the installed package (with its compiled _core) is tested.
# CMLARM_EXAMPLE: the C++ example program, for the test that Python and C++ reach the same configuration.
export CMLARM_EXAMPLE="$PWD/build/ctest/cpp/examples/reach_example"
cd tests && "$PY" -m pytest -q -p no:cacheprovider .
