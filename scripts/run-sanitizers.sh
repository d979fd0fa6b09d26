#!/usr/bin/env bash
# Sanitizers: an ASan + UBSan build of the C++ tests and of the Python module (a pytest subset runs
# against it), and a TSan build of the C++ tests that start threads. CI (.ci/run) runs it after
# the test command; alone, from anywhere:
#   bash scripts/run-sanitizers.sh
# Any report fails the run (-fno-sanitize-recover, halt_on_error).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
JOBS=${JOBS:-2}

"$PY" -m pip install --quiet pybind11 cmeel-eigen pytest
SITE=$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
PYBIND=$("$PY" -c 'import pybind11; print(pybind11.get_cmake_dir())')
# -O1 -g1 (line tables: the reports' stack traces name file and line): half the compile time of -O2 -g, and the
# optimization the sanitizers' documentation advises
common=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DCMLARM_BUILD_TESTS=ON -DCMLARM_NATIVE=OFF -DCMLARM_WERROR=OFF -DCMAKE_UNITY_BUILD=ON
        "-DCMAKE_PREFIX_PATH=$SITE;$PYBIND" -DPython_EXECUTABLE="$(command -v "$PY")")

build() {  # build DIR FLAGS TARGETS [more cmake options]: TARGETS "all" or a space-separated list
  local dir=$1 flags=$2 targets=$3
  shift 3
  cmake -S . -B "$dir" "${common[@]}" "$@" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" \
    -DCMAKE_SHARED_LINKER_FLAGS="$flags" -DCMAKE_MODULE_LINKER_FLAGS="$flags" >/dev/null
  # shellcheck disable=SC2086  # the targets' names, split
  cmake --build "$dir" -j "$JOBS" --target $targets >/dev/null
}
# The C++ tests that start threads of their own or through the library (shared CMLs and controllers, the
# codebooks' cache, factorize_batch, the tick's deadline): TSan runs these.
THREADED=(test_arm test_cml test_codebooks test_controller test_batch test_track)

start=$(date +%s)
echo "== sanitizers: ASan + UBSan (C++ tests and the Python module)"
t0=$SECONDS
build build/asan "-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all" all -DCMLARM_BUILD_PYTHON=ON
echo "== sanitizers: ASan + UBSan built in $(( SECONDS - t0 )) s"
ASAN_OPTIONS=detect_leaks=1:halt_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build/asan -j "$JOBS" --output-on-failure
pkg=build/asan/pkg
rm -rf "$pkg" && mkdir -p "$pkg"
# the library alone (its subpackages, such as cmlarm.records, included), without cmlarm.lab: the library's
# tests below never import the lab
tar -C python --exclude=cmlarm/lab --exclude=__pycache__ -cf - cmlarm | tar -C "$pkg" -xf -
cp build/asan/cpp/bindings/_core*.so "$pkg/cmlarm/"
# The Python interpreter is not instrumented: the ASan runtime is preloaded (with libstdc++, so that its
# exception interceptor resolves); leaks are Python's own, so leak detection is off here.
(cd tests && LD_PRELOAD="$(gcc -print-file-name=libasan.so) $(gcc -print-file-name=libstdc++.so)" PYTHONMALLOC=malloc \
  ASAN_OPTIONS=detect_leaks=0:halt_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  PYTHONPATH="$PWD/../$pkg" "$PY" -m pytest -q -p no:cacheprovider -x \
  core/test_hypervector.py core/test_fpe.py core/test_cml.py core/test_factorize.py core/test_threads.py core/test_interrupt.py \
  core/test_coarse.py scenes/test_scene.py)
echo "== sanitizers: ASan + UBSan done at $(( $(date +%s) - start )) s"
echo "== sanitizers: TSan (the C++ tests with threads: ${THREADED[*]})"
build build/tsan "-fsanitize=thread" "${THREADED[*]}"
echo "== sanitizers: TSan built at $(( $(date +%s) - start )) s"
# two at a time (most of their work is one thread's; each program fails the run on its first report)
printf '%s\n' "${THREADED[@]}" | xargs -P "$JOBS" -I{} env TSAN_OPTIONS=halt_on_error=1 build/tsan/cpp/tests/{} --gtest_brief=1
echo "== sanitizers: clean in $(( $(date +%s) - start )) s"
