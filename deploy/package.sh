#!/usr/bin/env bash
# Builds the Debian packages of every role into build/package/ (docs/deployment.md):
#   cdemo-common, cdemo-robot, cdemo-station, cdemo-store, cdemo-discovery
# Usage: deploy/package.sh [BUILD_DIR]   (default build/package; a Release tree with
# the install prefix /usr, so that the settings land in /etc/cdemo).
# Runtime Depends come from dpkg-shlibdeps (CPACK_DEBIAN_PACKAGE_SHLIBDEPS).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/package}
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/usr \
  -DCDEMO_BUILD_TESTS=OFF -DCDEMO_BUILD_BENCH=OFF "${launcher[@]}" >/dev/null
cmake --build "$build" -j "${CDEMO_JOBS:-2}" --target robot_agent cdemo_replay_tool \
  teacher_station cdemo_experiment corrections_store cdemo_policy_bounds cdemo_sweep
(cd "$build" && cpack -G DEB >cpack.log 2>&1) || { cat "$build/cpack.log"; exit 1; }
for deb in "$build"/cdemo-*.deb; do
  echo "== $deb"
  dpkg-deb -f "$deb" Package Version Depends
done
