#!/usr/bin/env bash
# ctest deploy_store_status: `corrections_store status` exits 2 with no store on the
# domain, 0 with a healthy one (and prints its revision and live count), and 2 again
# once it has stopped.
# Usage: store_status_test.sh BUILD_DIR DOMAIN.
set -euo pipefail
store_bin=$1/corrections_store/corrections_store
domain=$2
work=$(mktemp -d /tmp/cdemo_status_test.XXXXXX)
store_pid=""
cleanup() {
  [[ -n "$store_pid" ]] && { kill "$store_pid" 2>/dev/null || true; wait "$store_pid" 2>/dev/null || true; }
  rm -rf "$work"
}
trap cleanup EXIT
status() {
  set +e
  timeout 30 "$store_bin" --domain "$domain" status --timeout "$1" >"$work/status.out" 2>&1
  rc=$?
  set -e
}
status 1
[[ $rc -eq 2 ]] || { cat "$work/status.out"; echo "FAIL: no store: exit $rc, expected 2"; exit 1; }
"$store_bin" --db "$work/c.db" --domain "$domain" serve >"$work/store.log" 2>&1 &
store_pid=$!
status 10
grep -q "healthy, revision 0, 0 live corrections" "$work/status.out" && [[ $rc -eq 0 ]] ||
  { cat "$work/status.out" "$work/store.log"; echo "FAIL: healthy store: exit $rc"; exit 1; }
kill "$store_pid"
wait "$store_pid" || { echo "FAIL: the store did not stop cleanly"; exit 1; }
store_pid=""
status 2
[[ $rc -eq 2 ]] || { cat "$work/status.out"; echo "FAIL: stopped store: exit $rc, expected 2"; exit 1; }
echo "PASS: deploy_store_status"
