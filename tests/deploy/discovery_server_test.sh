#!/usr/bin/env bash
# ctest deploy_discovery_server: the shipped cdemo_ds_client profile, with the real
# fast-discovery-server (server id 0, the profile's RemoteServer prefix) on 127.0.0.1:
# `corrections_store status` reaches a store through the server, and does not once
# the server is gone (clients do not discover each other by themselves). The port is
# the test's own (the shipped profile's 11811 replaced in a copy), so that parallel runs
# do not collide; --interface lo limits both to loopback.
# Usage: discovery_server_test.sh BUILD_DIR SOURCE_DIR DOMAIN PORT.
# Exit 77 (skipped) without fast-discovery-server (package fastdds-tools).
set -euo pipefail
build=$1
src=$2
domain=$3
port=$4
server=$(command -v fast-discovery-server || true)
if [[ -z "$server" ]]; then
  echo "SKIP: fast-discovery-server not found (deploy/install-deps.sh installs fastdds-tools)"
  exit 77
fi
store_bin=$build/corrections_store/corrections_store
work=$(mktemp -d /tmp/cdemo_ds_test.XXXXXX)
pids=()
# SIGINT: fast-discovery-server removes its shared-memory segments only on SIGINT.
cleanup() {
  for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*"
  tail -5 "$work"/*.log
  exit 1
}
grep -q '<RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">' \
  "$src/deploy/qos/cdemo_qos.xml" || fail "cdemo_ds_client has no RemoteServer prefix of id 0"
sed "s|<port>11811</port>|<port>$port</port>|" "$src/deploy/qos/cdemo_qos.xml" >"$work/qos.xml"
dds=(--domain "$domain" --qos-file "$work/qos.xml" --participant-profile cdemo_ds_client
  --interface lo)

"$server" -i 0 -l 127.0.0.1 -p "$port" >"$work/server.log" 2>&1 &
server_pid=$!
pids+=($server_pid)
"$store_bin" --db "$work/c.db" "${dds[@]}" serve >"$work/store.log" 2>&1 &
pids+=($!)
timeout 30 "$store_bin" "${dds[@]}" status --timeout 10 >"$work/status.log" 2>&1 ||
  fail "no store through the discovery server"
grep -q "healthy" "$work/status.log" || fail "status did not print the store's health"
echo "ok: store reached through the discovery server"

kill -INT "$server_pid"
wait "$server_pid" 2>/dev/null || true
set +e
timeout 30 "$store_bin" "${dds[@]}" status --timeout 3 >"$work/status_no_server.log" 2>&1
rc=$?
set -e
[[ $rc -eq 2 ]] || fail "without the server, status exited $rc (expected 2: unreachable)"
echo "ok: without the server a new client finds no store"
echo "PASS: deploy_discovery_server"
