#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds (Release), runs ctest.
# Usage: deploy/run-tests.sh [extra ctest arguments, e.g. -L core]
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release
# Stray shared-memory segments from an earlier crash would be no fault of this run.
ctest --preset release "$@"
