#!/usr/bin/env bash
# Fuzzing: builds cpp/fuzz/fuzz_core.cpp with libFuzzer + ASan + UBSan (Debian's clang, installed when
# missing and we are root) and runs it for FUZZ_SECONDS (default 60) from the corpus in cpp/fuzz/corpus
# (new inputs it finds go to build/fuzz/corpus, not into the repository). CI (.ci/run) runs it; alone:
#   bash scripts/run-fuzz.sh
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
SECONDS_TO_RUN=${FUZZ_SECONDS:-60}

if ! command -v clang++ >/dev/null; then
  if [ "$(id -u)" = 0 ]; then
    echo "== installing clang"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang >/dev/null
  else
    echo "clang++ is missing: apt-get install clang (as root), then run again" >&2
    exit 1
  fi
fi
EIGEN=/usr/include/eigen3
if [ ! -d "$EIGEN" ]; then
  "$PY" -m pip install --quiet cmeel-eigen
  EIGEN="$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/cmeel.prefix/include/eigen3"
fi
mkdir -p build/fuzz/corpus
echo "== fuzz: building"
flags=(-std=c++17 -O1 -g1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -Icpp/include -Icpp/src -isystem "$EIGEN")
rm -rf build/fuzz/obj build/fuzz/cfg && mkdir -p build/fuzz/obj
# The library's sources in the batches of its unity build (CMake writes them when it configures, so Eigen's headers
# are read a few times instead of once a source), the sources those leave out, and the fuzz target: ${JOBS:-2} at
# a time; then the link.
SITE=$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
cmake -S . -B build/fuzz/cfg -DCMAKE_UNITY_BUILD=ON -DCMLARM_BUILD_TESTS=OFF -DCMLARM_BUILD_EXAMPLES=OFF \
  -DCMLARM_BUILD_PYTHON=OFF "-DCMAKE_PREFIX_PATH=$SITE" >/dev/null
units=(build/fuzz/cfg/cpp/CMakeFiles/cmlarm.dir/Unity/unity_*_cxx.cxx)
batched=$(sed -n 's|^#include "\(.*\)"$|\1|p' "${units[@]}" | sort)
alone=$(find "$PWD/cpp/src" -name '*.cpp' | sort | comm -23 - <(echo "$batched"))
# shellcheck disable=SC2086  # the lists, split
printf '%s\n' "${units[@]}" $alone "$PWD/cpp/fuzz/fuzz_core.cpp" | xargs -P "${JOBS:-2}" -I{} \
  sh -c 'clang++ "$@" -c "$0" -o "build/fuzz/obj/$(basename "$0" | tr . _).o"' {} "${flags[@]}"
clang++ "${flags[@]}" build/fuzz/obj/*.o -o build/fuzz/fuzz_core -lpthread
echo "== fuzz: ${SECONDS_TO_RUN} s"
rc=0
ASAN_OPTIONS=detect_leaks=1 ./build/fuzz/fuzz_core -max_total_time="$SECONDS_TO_RUN" -max_len=512 -timeout=10 \
  -print_final_stats=1 build/fuzz/corpus cpp/fuzz/corpus > build/fuzz/log.txt 2>&1 || rc=$?
grep -E "stat::|INFO: seed corpus|SUMMARY|ERROR|runtime error|crash-|Test unit written" build/fuzz/log.txt || true
if [ "$rc" -ne 0 ]; then
  tail -60 build/fuzz/log.txt >&2
  echo "fuzz: failed (exit $rc); the input is in the file named above" >&2
  exit "$rc"
fi
echo "== fuzz: clean"
