#!/usr/bin/env bash
# The README's C++ quick start, run as it stands: the bash block after the `cpp-quickstart` marker in
# README.md, in a scratch copy of the repository's files, with the python3 of $PYTHON (default: the one on
# PATH) first on PATH and nothing else set (no CMAKE_PREFIX_PATH): what a new user's shell has after the
# README's install. scripts/run-tests.sh calls it. Alone, from anywhere:
#   bash scripts/cpp-quickstart.sh
set -euo pipefail
cd "$(dirname "$0")/.."
PY=$(command -v "${PYTHON:-python3}")

block=$(awk '/<!-- cpp-quickstart/ {found = 1; next} found && /^```bash/ {inside = 1; next}
             inside && /^```/ {exit} inside {print}' README.md)
if [ -z "$block" ]; then
  echo "cpp-quickstart: no bash block after the cpp-quickstart marker in README.md" >&2
  exit 1
fi

scratch=$(mktemp -d "${TMPDIR:-/tmp}/cmlarm-quickstart.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
# the repository's files as they are now (tracked and new, not ignored), without the build trees
git ls-files -z --cached --others --exclude-standard | while IFS= read -r -d '' f; do
  [ -f "$f" ] && mkdir -p "$scratch/$(dirname "$f")" && cp -p "$f" "$scratch/$f"
done

bin="$scratch/.bin"  # a python3 that runs $PY (a venv's too: a symlink would lose the venv), first on PATH
mkdir -p "$bin" && printf '#!/bin/sh\nexec "%s" "$@"\n' "$PY" > "$bin/python3" && chmod +x "$bin/python3"
echo "== the README's C++ quick start, in $scratch"
# $PY's folder next, as in a shell where its venv is active (its cmake, if pip installed one there)
(cd "$scratch" && env -u CMAKE_PREFIX_PATH PATH="$bin:$(dirname "$PY"):$PATH" bash -euxo pipefail -c "$block")
echo "== the README's C++ quick start: done"
