#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds (Release) and the two
# libFuzzer targets (preset fuzz, clang), runs a short bounded run of each fuzzer
# (docs/store.md, "Fuzzing"), then the Release ctest, then builds the Debian packages
# and checks them on a fresh Debian 12 (without extra arguments only).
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

# The packages (issue 26: deploy/package.sh broke on main and nothing noticed): build
# them, then install them on a fresh minbase Debian 12 and run the roles with security
# on (deploy/chroot-check.sh). The minbase tree is made once with debootstrap from the
# Debian mirror and kept pristine in $CDEMO_CHROOT_CACHE; each run works on a copy.
# Skipped only with CDEMO_SKIP_PACKAGES=1 (say so in the hand-over if you do).
if [[ ${CDEMO_SKIP_PACKAGES:-0} != 1 && $# -eq 0 ]]; then
  package_start=$SECONDS
  bash deploy/package.sh
  pristine=${CDEMO_CHROOT_CACHE:-/var/cache/cdemo/bookworm-minbase}
  if [[ ! -x "$pristine/bin/bash" ]]; then
    rm -rf "$pristine.partial" && mkdir -p "$(dirname "$pristine")"
    debootstrap --variant=minbase bookworm "$pristine.partial" http://deb.debian.org/debian \
      >/dev/null
    mv "$pristine.partial" "$pristine"
  fi
  fresh=$(mktemp -d /tmp/cdemo-chroot.XXXXXX)
  trap 'umount "$fresh/proc" 2>/dev/null || true; rm -rf "$fresh"' EXIT
  cp -a "$pristine/." "$fresh/"
  bash deploy/chroot-check.sh "$fresh" build/package
  echo "run-tests: packages and chroot check took $((SECONDS - package_start)) s"
fi
