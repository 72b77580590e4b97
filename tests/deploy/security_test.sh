#!/usr/bin/env bash
# ctest deploy_security: DDS Security with real processes on one host (label security).
# A store with the store identity; then, each bounded in time:
#   * an unauthenticated CLI cannot submit (it never reaches the store);
#   * an unauthenticated robot cannot read the corrections (nor the store status);
#   * an unauthenticated station cannot answer a secured robot's requests;
#   * a robot identity cannot act as a teacher (no teacher_feedback writer);
#   * a teacher identity can submit, and can answer a robot's request;
#   * a robot identity reads the corrections the teacher added;
#   * a robot identity cannot retract or revert: the CLI cannot create the
#     cdemo/teacher_command writer, and a plain DDS program (rogue_submitter) that
#     writes a retract or revert on cdemo/correction_submit, which a robot may publish,
#     is answered REJECTED; the store's revision and live count do not change;
#   * an unauthenticated participant's teacher command reaches no store;
#   * a teacher identity retracts and reverts (the store changes);
#   * --partition: identities made with CDEMO_PARTITIONS=team-a serve, submit, answer
#     (a team-a station, not the default partition's) and catch up in partition team-a
#     beside the default partition's store, which sees none of it; a team-a identity
#     cannot join the default partition, nor a default one team-a.
# Usage: security_test.sh BUILD_DIR SOURCE_DIR DOMAIN ROGUE_SUBMITTER.
# Exit 77 (skipped) without openssl.
set -euo pipefail
build=$1
src=$2
domain=$3
rogue_bin=$4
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
CDEMO_PARTITIONS=team-a bash "$src/deploy/security/make-certs.sh" "$pki" store-a robot-11 \
  teacher-a >/dev/null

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

robot() {  # name, then extra arguments; $robot_id (default 1)
  local name=$1
  shift
  timeout 90 "$robot_bin" --scenario "$src/scenarios/case1.yaml" --trials 1 --no-plot \
    --no-progress --robot-id "${robot_id:-1}" --cache "$work/$name.cache.json" "${dds[@]}" "$@" \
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

# The store as `corrections_store status` reports it ("revision R, N live corrections").
store_state() {  # extra arguments (partition, identity)
  timeout 30 "$store_bin" "${dds[@]}" "$@" status --timeout 10 2>/dev/null |
    sed -n 's/.*\(revision [0-9]*, [0-9]* live\).*/\1/p'
}
cli() {  # name, then the CLI's arguments
  local name=$1
  shift
  timeout 60 "$store_bin" --db "$work/c.db" "${dds[@]}" --timeout-ms 15000 "$@" \
    >"$work/$name.out" 2>"$work/$name.err"
}
rogue() {  # name, then rogue_submitter's arguments; sets rogue_rc
  local name=$1
  shift
  set +e
  timeout 30 "$rogue_bin" --domain "$domain" --timeout-ms 4000 "$@" >"$work/$name.out" \
    2>"$work/$name.err"
  rogue_rc=$?
  set -e
}

# Retract and revert: a robot identity cannot, the store does not change.
before=$(store_state --security-dir "$pki/robot-1")
[[ "$before" =~ ^revision\ [1-9][0-9]*,\ [1-9][0-9]*\ live$ ]] ||
  fail "unexpected store state before the retracts: '$before'"
# Supersede too (issue 26: a robot's supersede of alice's correction was committed).
for op in retract revert supersede; do
  target=1
  [[ $op == revert ]] && target=0
  if [[ $op != supersede ]]; then  # the CLI has no supersede command
    cli robot_$op --security-dir "$pki/robot-1" $op $target &&
      fail "the CLI with a robot identity could $op"
    grep -q "cdemo/teacher_command" "$work/robot_$op.err" ||
      fail "robot $op through the CLI: failed, but not on cdemo/teacher_command"
  fi
  rogue rogue_submit_$op --security-dir "$pki/robot-1" --topic submit --op $op --target $target
  [[ $rogue_rc -eq 1 ]] && grep -q "rejected.*teacher command" "$work/rogue_submit_$op.out" ||
    fail "a robot identity's $op on correction_submit: exit $rogue_rc, $(cat "$work/rogue_submit_$op.out")"
  rogue rogue_teacher_$op --security-dir "$pki/robot-1" --topic teacher --op $op --target $target
  [[ $rogue_rc -eq 3 ]] ||
    fail "a robot identity made a teacher_command writer: exit $rogue_rc, $(cat "$work/rogue_teacher_$op.out")"
done
rogue rogue_unauth --topic teacher --op revert --target 0
[[ $rogue_rc -eq 2 ]] ||
  fail "an unauthenticated teacher command was answered: exit $rogue_rc, $(cat "$work/rogue_unauth.out")"
after=$(store_state --security-dir "$pki/robot-1")
[[ "$after" == "$before" ]] || fail "the store changed under the refused commands: $before -> $after"
grep -q "refused a sample on cdemo/correction_submit from writer .*teacher command" \
  "$work/store.err" || fail "the store did not log the refused teacher commands"
pass "robot identity cannot retract, revert or supersede, nor can an unauthenticated one ($after)"

# A teacher identity retracts, then reverts to before the retract.
rev_before=${before#revision }
rev_before=${rev_before%%,*}
cli teacher_retract --security-dir "$pki/teacher-alice" retract 1 ||
  fail "a teacher identity could not retract"
grep -q "retract: committed" "$work/teacher_retract.out" || fail "teacher retract: no commit"
retracted=$(store_state --security-dir "$pki/robot-1")
[[ "$retracted" != "$before" ]] || fail "the teacher's retract did not change the store"
cli teacher_revert --security-dir "$pki/teacher-alice" revert "$rev_before" ||
  fail "a teacher identity could not revert"
grep -q "revert: committed" "$work/teacher_revert.out" || fail "teacher revert: no commit"
reverted=$(store_state --security-dir "$pki/robot-1")
[[ "${reverted#*, }" == "${before#*, }" && "$reverted" != "$before" ]] ||
  fail "revert to $rev_before: $before -> $retracted -> $reverted"
pass "teacher identity retracts and reverts ($before -> $retracted -> $reverted)"

# --partition team-a: its own store, teacher and robot beside the default partition's.
default_state=$(store_state --security-dir "$pki/robot-1")
"$store_bin" --db "$work/team_a.db" "${dds[@]}" --partition team-a --security-dir "$pki/store-a" \
  serve >"$work/store_a.out" 2>"$work/store_a.err" &
pids+=($!)
for _ in $(seq 100); do
  grep -q "serving on DDS domain" "$work/store_a.err" && break
  sleep 0.1
done
grep -q "serving on DDS domain" "$work/store_a.err" || fail "the team-a store did not start"
timeout 60 "$store_bin" --db "$work/team_a.db" "${dds[@]}" --partition team-a --timeout-ms 15000 \
  --security-dir "$pki/teacher-a" import "$src/docs/examples/corrections.json" \
  >"$work/team_a_import.out" 2>"$work/team_a_import.err" ||
  fail "a team-a teacher could not submit in partition team-a"
grep -q "writing through it" "$work/team_a_import.err" ||
  fail "the team-a import did not go through the team-a store"
"$station_bin" "${dds[@]}" --partition team-a --auto approve-all --teacher-id team-a-teacher \
  --security-dir "$pki/teacher-a" >"$work/station_a.out" 2>"$work/station_a.err" &
pids+=($!)
robot_id=11 robot robot_team_a --mode demo --deadline-ms 3000 --wait-teacher-ms 15000 \
  --wait-store-ms 10000 --partition team-a --security-dir "$pki/robot-11" ||
  fail "the team-a robot failed"
grep -q "correction set at revision [1-9]" "$work/robot_team_a.err" ||
  fail "a team-a robot did not catch up in partition team-a"
grep -q "teacher team-a-teacher approved" "$work/robot_team_a.err" ||
  fail "the team-a teacher did not answer the team-a robot"
grep -q "teacher alice" "$work/robot_team_a.err" &&
  fail "the default partition's teacher answered a team-a robot"
[[ "$(store_state --security-dir "$pki/robot-1")" == "$default_state" ]] ||
  fail "team-a's import reached the default partition's store"
set +e
robot_id=11 robot robot_team_a_default --mode ha+cd --wait-store-ms 3000 \
  --security-dir "$pki/robot-11"
rc_a_default=$?
robot robot_1_team_a --mode ha+cd --wait-store-ms 3000 --partition team-a \
  --security-dir "$pki/robot-1"
rc_1_team_a=$?
set -e
[[ $rc_a_default -ne 0 ]] && grep -q "cannot create" "$work/robot_team_a_default.err" ||
  fail "a team-a identity joined the default partition (exit $rc_a_default)"
[[ $rc_1_team_a -ne 0 ]] && grep -q "cannot create" "$work/robot_1_team_a.err" ||
  fail "a default-partition identity joined partition team-a (exit $rc_1_team_a)"
pass "--partition under security: team-a serves, teaches and catches up apart; no identity leaves its partitions"
echo "PASS: deploy_security"
