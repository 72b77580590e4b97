#!/usr/bin/env bash
# ctest deploy_install_tree: `cmake --install` into a temporary tree, moved elsewhere
# (relocatable), has the programs, the QoS file, the units and the settings, and an
# installed robot_agent finds the installed QoS file by itself (no --qos-file, no
# $CDEMO_QOS_FILE) and runs a short headless trial with it.
# Usage: install_tree_test.sh BUILD_DIR DOMAIN. Exit 77 (skipped) without cmake.
set -euo pipefail
build=$1
domain=$2
if ! command -v cmake >/dev/null; then
  echo "SKIP: cmake not on PATH, cannot run cmake --install"
  exit 77
fi
work=$(mktemp -d /tmp/cdemo_install_test.XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() {
  echo "FAIL: $*"
  exit 1
}

DESTDIR=$work/stage cmake --install "$build" --prefix /opt/cdemo >"$work/install.log" 2>&1 ||
  { cat "$work/install.log"; fail "cmake --install failed"; }
mv "$work/stage/opt/cdemo" "$work/moved"
root=$work/moved
for f in bin/robot_agent bin/corrections_store bin/teacher_station bin/cdemo_experiment bin/cdemo_policy_bounds \
  bin/cdemo_replay share/cdemo/qos/cdemo_qos.xml share/cdemo/scenarios/case1.yaml \
  share/cdemo/security/make-certs.sh share/cdemo/security/governance.xml \
  lib/sysctl.d/60-cdemo.conf lib/systemd/system/corrections_store.service \
  lib/systemd/system/robot_agent@.service lib/systemd/system/cdemo-discovery.service; do
  [[ -e "$root/$f" ]] || fail "$f not installed"
done
for ini in corrections_store.ini robot_agent.ini teacher_station.ini discovery.env; do
  [[ -n "$(find "$work/stage" -path "*/cdemo/$ini")" ]] || fail "settings $ini not installed"
done
grep -q 'fast-discovery-server -i' "$root/lib/systemd/system/cdemo-discovery.service" ||
  fail "the discovery unit does not run fast-discovery-server itself"

# The installed robot, in its own folder, with nothing pointing at the source tree.
cd "$work"
set +e
env -u CDEMO_QOS_FILE timeout 120 "$root/bin/robot_agent" \
  --scenario "$root/share/cdemo/scenarios/case1.yaml" --mode ha+cd --trials 1 --no-plot \
  --no-progress --wait-store-ms 0 --cache "$work/cache.json" --domain "$domain" \
  --log-level debug >"$work/robot.out" 2>"$work/robot.err"
rc=$?
set -e
expected="QoS profiles from $root/share/cdemo/qos/cdemo_qos.xml"
if [[ $rc -ne 0 ]] || ! grep -qF "$expected" "$work/robot.err"; then
  echo "--- robot_agent exit $rc, stderr:"
  tail -20 "$work/robot.err"
  fail "installed robot_agent did not run on the installed QoS file ($expected)"
fi
echo "PASS: installed tree relocated to $root; robot_agent used its QoS file"
