#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds (Release) and the two
# libFuzzer targets (preset fuzz, clang), runs a short bounded run of each fuzzer
# (docs/store.md, "Fuzzing"), then the Release ctest.
# Usage: deploy/run-tests.sh [extra ctest arguments, e.g. -L core]
# The extra arguments go to both ctest runs, so `-L core` runs no fuzzer and
# `-L fuzz` only the fuzzers.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release

# install-deps.sh installs clang-14 and libFuzzer, so a missing one is a broken
# machine, not a reason to skip the fuzzers.
if ! command -v clang++-14 >/dev/null; then
  echo "run-tests: clang++-14 not found; the fuzz step needs it (deploy/install-deps.sh)" >&2
  exit 1
fi
fuzz_start=$SECONDS
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz
fuzz_work=build/fuzz/corrections_store/fuzz/fuzz_work
rm -rf "$fuzz_work"  # so only this run's figures are printed
ctest --preset fuzz "$@"
cat "$fuzz_work"/*/summary.txt 2>/dev/null || true
echo "run-tests: fuzz step took $((SECONDS - fuzz_start)) s"

ctest --preset release "$@"
