#!/usr/bin/env bash
# Installs what the tests need and runs every suite: the C++ unit tests and the example against the
# installed package (ctest) and the README's C++ quick start, beside the Python tests (pytest). Run from
# anywhere:
#   bash scripts/run-tests.sh
# Uses the python3 on PATH (a virtual environment if one is active). Needs GoogleTest: Debian's
# libgtest-dev is installed with apt-get when missing and we are root.
#
# After the install, two lanes run at once, one core each: the Python lane (pytest, then the README's C++ quick
# start, then $CMLARM_AFTER_PYTEST if set) and the C++ lane (the ctest build, ctest, the example against the
# installed package, then $CMLARM_AFTER_CTEST if set); CI sets the two to the fuzzing and the sanitizers. Each
# lane's output goes to a log under build/lanes/, printed whole when both are done; the run fails if either
# does. Each step prints its time.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
JOBS=${JOBS:-2}
ROOT=$PWD
AGREE=arm/test_arm.py::test_python_and_cpp_example_agree  # needs the C++ lane's example program

step() {  # step NAME COMMAND...: runs it, then prints its time
  local name=$1 t0=$SECONDS
  shift
  echo "== $name"
  "$@"
  echo "== $name: $(( SECONDS - t0 )) s"
}

have_gtest() {  # Debian's libgtest-dev in either of its layouts
  local f
  for f in /usr/lib/*/cmake/GTest/GTestConfig.cmake /usr/lib/cmake/GTest/GTestConfig.cmake; do
    [ -f "$f" ] && return 0
  done
  return 1
}

install() {
  if ! have_gtest; then
    if [ "$(id -u)" = 0 ]; then
      echo "installing GoogleTest (libgtest-dev)"
      apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libgtest-dev >/dev/null
    else
      echo "GoogleTest is missing: apt-get install libgtest-dev (as root), then run again" >&2
      exit 1
    fi
  fi
  "$PY" -m pip install --quiet --upgrade pip
  "$PY" -m pip install --quiet ".[test,sweep,robots,sim,planners,pose]" cmeel-eigen
}

ctest_build() {
  # Eigen: a system libeigen3-dev if present, otherwise the cmeel-eigen wheel in this Python's site-packages.
  local site
  site=$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
  cmake -S . -B build/ctest -DCMAKE_BUILD_TYPE=Release -DCMLARM_BUILD_TESTS=ON -DCMLARM_BUILD_EXAMPLES=ON \
    -DCMLARM_WERROR=ON -DCMAKE_UNITY_BUILD=ON -DCMAKE_PREFIX_PATH="$site" >/dev/null
  cmake --build build/ctest -j "$JOBS"
}

cpp_lane() {
  step "C++: configure and build" ctest_build
  step "C++: ctest" ctest --test-dir build/ctest --output-on-failure -j "$JOBS"
  # the example program against the installed Python package: the same configurations
  (cd tests && export CMLARM_EXAMPLE="$ROOT/build/ctest/cpp/examples/reach_example" &&
    step "C++ and Python: the example agrees" "$PY" -m pytest -q -p no:cacheprovider "$AGREE")
  if [ -n "${CMLARM_AFTER_CTEST:-}" ]; then
    step "$CMLARM_AFTER_CTEST" bash -c "$CMLARM_AFTER_CTEST"
  fi
}

python_lane() {
  # Run from outside the source tree so that the installed package (with its compiled _core) is tested; the
  # test of the C++ example runs in the C++ lane, once the example is built.
  (cd tests && step "Python: pytest" "$PY" -m pytest -q -p no:cacheprovider --durations=25 . --deselect "$AGREE")
  step "C++: the README's quick start, as it stands (scripts/cpp-quickstart.sh)" env PYTHON="$PY" bash scripts/cpp-quickstart.sh
  if [ -n "${CMLARM_AFTER_PYTEST:-}" ]; then
    step "$CMLARM_AFTER_PYTEST" bash -c "$CMLARM_AFTER_PYTEST"
  fi
}

step "pip install .[test,sweep,robots,sim,planners,pose] (builds the extension)" install
lanes=build/lanes
mkdir -p "$lanes"
cpp_lane > "$lanes/cpp.log" 2>&1 &
cpp=$!
python_lane > "$lanes/python.log" 2>&1 &
python=$!
trap 'kill "$cpp" "$python" 2>/dev/null || true' INT TERM
cpp_rc=0 python_rc=0
wait "$cpp" || cpp_rc=$?
wait "$python" || python_rc=$?
echo "== the C++ lane (exit $cpp_rc)"
cat "$lanes/cpp.log"
echo "== the Python lane (exit $python_rc)"
cat "$lanes/python.log"
if [ "$cpp_rc" -ne 0 ] || [ "$python_rc" -ne 0 ]; then
  echo "run-tests: failed (C++ lane exit $cpp_rc, Python lane exit $python_rc)" >&2
  exit 1
fi
