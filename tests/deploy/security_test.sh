#!/usr/bin/env bash
# ctest deploy_security: DDS Security with real processes on one host (label security).
# A store with the store identity; then, each bounded in time:
#   * an unauthenticated CLI cannot submit (it never reaches the store);
#   * an unauthenticated robot cannot read the corrections (nor the store status);
#   * an unauthenticated station cannot answer a secured robot's requests;
#   * a robot identity cannot act as a teacher (no teacher_feedback writer);
#   * a teacher identity can submit, and can answer a robot's request;
#   * a robot identity reads the corrections the teacher added.
# Usage: security_test.sh BUILD_DIR SOURCE_DIR DOMAIN. Exit 77 (skipped) without openssl.
set -euo pipefail
build=$1
src=$2
domain=$3
if ! command -v openssl >/dev/null; then
  echo "SKIP: openssl not on PATH (deploy/install-deps.sh installs it)"
  exit 77
fi
store_bin=$build/corrections_store/corrections_store
robot_bin=$build/robot_agent/app/robot_agent
station_bin=$build/teacher_station/teacher_station
work=$(mktemp -d /tmp/cdemo_security_test.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*"
  for f in "$work"/*.err; do
    echo "--- $f"
    tail -8 "$f"
  done
  exit 1
}
pass() { echo "ok: $*"; }
dds=(--domain "$domain")
pki=$work/pki
bash "$src/deploy/security/make-certs.sh" "$pki" store robot-1 teacher-alice >/dev/null

"$store_bin" --db "$work/c.db" "${dds[@]}" --security-dir "$pki/store" serve \
  >"$work/store.out" 2>"$work/store.err" &
pids+=($!)
for _ in $(seq 100); do
  grep -q "serving on DDS domain" "$work/store.err" && break
  sleep 0.1
done
grep -q "serving on DDS domain" "$work/store.err" || fail "the secured store did not start"

# Unauthenticated CLI: the store holds the lock, so the CLI goes over DDS and finds nobody.
if timeout 30 "$store_bin" --db "$work/c.db" "${dds[@]}" --timeout-ms 3000 import \
  "$src/docs/examples/corrections.json" >"$work/rogue_import.out" 2>"$work/rogue_import.err"; then
  fail "an unauthenticated CLI submitted to the secured store"
fi
grep -q "not reachable" "$work/rogue_import.err" || fail "unauthenticated import: unexpected error"
pass "unauthenticated participant cannot submit"

# A teacher identity submits.
timeout 60 "$store_bin" --db "$work/c.db" "${dds[@]}" --timeout-ms 15000 \
  --security-dir "$pki/teacher-alice" import "$src/docs/examples/corrections.json" \
  >"$work/teacher_import.out" 2>"$work/teacher_import.err" ||
  fail "a teacher identity could not submit"
grep -q "committed at revision" "$work/teacher_import.out" || fail "teacher import: no commit"
pass "teacher identity can submit"

robot() {  # name, then extra arguments
  local name=$1
  shift
  timeout 90 "$robot_bin" --scenario "$src/scenarios/case1.yaml" --trials 1 --no-plot \
    --no-progress --robot-id 1 --cache "$work/$name.cache.json" "${dds[@]}" "$@" \
    >"$work/$name.out" 2>"$work/$name.err"
}

# Reading the corrections: the secured robot catches up, an unauthenticated one cannot.
robot robot_ok --mode ha+cd --wait-store-ms 10000 --security-dir "$pki/robot-1" ||
  fail "the secured robot failed"
grep -q "correction set at revision [1-9]" "$work/robot_ok.err" ||
  fail "a robot identity did not read the corrections"
pass "robot identity reads the corrections"
robot robot_rogue --mode ha+cd --wait-store-ms 3000 || fail "the unauthenticated robot failed"
grep -q "no corrections store reachable" "$work/robot_rogue.err" ||
  fail "an unauthenticated robot reached the store"
grep -q "correction set at revision [1-9]" "$work/robot_rogue.err" &&
  fail "an unauthenticated robot read the corrections"
pass "unauthenticated participant cannot read the corrections"

# A robot identity cannot create the teacher's answer writer.
if timeout 30 "$station_bin" "${dds[@]}" --auto approve-all --max-answers 1 --teacher-id mallory \
  --security-dir "$pki/robot-1" >"$work/robot_teacher.out" 2>"$work/robot_teacher.err"; then
  fail "a robot identity ran as a teacher"
fi
grep -q "teacher_feedback" "$work/robot_teacher.err" ||
  fail "robot as teacher: failed, but not on teacher_feedback"
pass "robot identity cannot act as a teacher"

# An unauthenticated station does not reach a secured robot in demo mode.
"$station_bin" "${dds[@]}" --auto approve-all --teacher-id rogue >"$work/rogue_station.out" \
  2>"$work/rogue_station.err" &
pids+=($!)
robot robot_demo_rogue --mode demo --deadline-ms 300 --wait-teacher-ms 3000 \
  --wait-store-ms 3000 --security-dir "$pki/robot-1" || fail "the demo robot failed"
grep -q "teacher rogue" "$work/robot_demo_rogue.err" &&
  fail "an unauthenticated station answered a secured robot"
grep -q "no teacher station after" "$work/robot_demo_rogue.err" ||
  fail "the secured robot saw a teacher station"
pass "unauthenticated participant cannot answer a request"

# A teacher identity answers.
"$station_bin" "${dds[@]}" --auto approve-all --teacher-id alice \
  --security-dir "$pki/teacher-alice" >"$work/station.out" 2>"$work/station.err" &
pids+=($!)
robot robot_demo --mode demo --deadline-ms 3000 --wait-teacher-ms 15000 --wait-store-ms 10000 \
  --security-dir "$pki/robot-1" || fail "the demo robot with a teacher failed"
grep -q "teacher alice approved" "$work/robot_demo.err" ||
  fail "a teacher identity did not answer the robot"
pass "teacher identity answers a robot's request"
echo "PASS: deploy_security"
