#!/usr/bin/env bash
# ctest deploy_netns: the store, two robots, a teacher and a discovery server, each in
# its own network namespace ("host"), joined by veth pairs to a bridge in a namespace
# of its own; every program runs with --interface eth0 and the shipped profiles.
#   A. cdemo_lan (multicast discovery): robot 1 in demo mode is taught by a scripted
#      teacher (teacher_station --auto revise-all); robot 2 (ha+cd) catches up with the
#      store and uses those corrections in its trials.
#   B. partition: robot 2 (a long-lived demo robot with no teacher, which follows the
#      store with its live set and cache) loses its link; a teacher adds corrections;
#      robot 2 does not see them; its link comes back and it catches up.
#   C. the store cut off: robot 1 runs from its cache (and uses its corrections),
#      robot 2 keeps running; the store comes back, a teacher adds more, robot 2 catches up.
#   D. multicast blocked (nft drops 224.0.0.0/4 in every host, checked: a cdemo_lan
#      client no longer finds the store and the drop counters grow), then
#      cdemo_ds_client through fast-discovery-server: robot 2 catches up through it.
# Every wait is bounded; namespaces and processes go on every exit (trap). Processes
# run with a private /dev/shm (a mount namespace of their own), so none can leave a
# segment in the host's.
# Usage: netns_test.sh BUILD_DIR SOURCE_DIR DOMAIN. Exit 77 (skipped) where network
# namespaces, veth pairs or bridges cannot be made, or ip, nft, unshare or
# fast-discovery-server are missing (deploy/install-deps.sh installs them).
set -euo pipefail
build=$1
src=$2
domain=$3
skip() {
  echo "SKIP: $*"
  exit 77
}
for tool in ip nft unshare fast-discovery-server; do
  command -v "$tool" >/dev/null || skip "$tool not found (deploy/install-deps.sh installs it)"
done
store_bin=$build/corrections_store/corrections_store
robot_bin=$build/robot_agent/app/robot_agent
station_bin=$build/teacher_station/teacher_station
work=$(mktemp -d /tmp/cdemo_netns_test.XXXXXX)
tag=cd$$  # namespace names: cd<pid>-<host>
hosts=(store r1 r2 teach ds)
declare -A addr=([store]=10.77.0.1 [r1]=10.77.0.11 [r2]=10.77.0.12 [teach]=10.77.0.20
  [ds]=10.77.0.5)
declare -A pid_of=()
started=$(date +%s.%N)

cleanup() {
  local p ns
  for p in "${pid_of[@]}"; do kill -INT "$p" 2>/dev/null || true; done
  for p in "${pid_of[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
    wait "$p" 2>/dev/null || true
  done
  for ns in "${hosts[@]}" br; do
    ip netns pids "$tag-$ns" 2>/dev/null | xargs -r kill -KILL 2>/dev/null || true
    ip netns del "$tag-$ns" 2>/dev/null || true
  done
  [[ -n "${CDEMO_KEEP_WORK:-}" ]] || rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
fail() {
  echo "FAIL: $*"
  for f in "$work"/*.err "$work"/*.log; do
    [[ -e "$f" ]] || continue
    echo "--- $f"
    tail -6 "$f"
  done
  exit 1
}
since() { awk -v a="$1" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }'; }
pass() { echo "ok ($(since "$started") s): $*"; }

# ---------------------------------------------------------------- the network
ip netns add "$tag-br" 2>"$work/netns.err" || skip "cannot create network namespaces: $(cat "$work/netns.err")"
ip -n "$tag-br" link add br0 type bridge 2>"$work/netns.err" ||
  skip "cannot create a bridge: $(cat "$work/netns.err")"
ip -n "$tag-br" link set br0 up
ip -n "$tag-br" link set lo up
for h in "${hosts[@]}"; do
  ns=$tag-$h
  ip netns add "$ns"
  # Made inside the bridge's namespace: nothing is added to the host's own network.
  ip -n "$tag-br" link add "p-$h" type veth peer name eth0 netns "$ns" 2>"$work/netns.err" ||
    skip "cannot create veth pairs: $(cat "$work/netns.err")"
  ip -n "$tag-br" link set "p-$h" master br0 up
  ip -n "$ns" link set lo up
  ip -n "$ns" addr add "${addr[$h]}/24" dev eth0
  ip -n "$ns" link set eth0 up
  # Multicast leaves through eth0 (there is no default route in a namespace).
  ip -n "$ns" route add 224.0.0.0/4 dev eth0
done

link() {  # host up|down: that host's cable at the bridge
  ip -n "$tag-br" link set "p-$1" "$2"
}

# `$in_host HOST PROGRAM ARGS...` runs a program in that host's namespace with a private
# /dev/shm (a command, so that `timeout` can run it; the program keeps the PID).
cat >"$work/in_host" <<EOF
#!/bin/sh
ns=$tag-\$1
shift
exec ip netns exec "\$ns" unshare -m sh -c 'mount -t tmpfs cdemo_shm /dev/shm && exec "\$@"' sh "\$@"
EOF
chmod +x "$work/in_host"
in_host=$work/in_host

qos=$work/qos.xml
ds_port=11911
sed "s|<address>127.0.0.1</address><port>11811</port>|<address>${addr[ds]}</address><port>$ds_port</port>|" \
  "$src/deploy/qos/cdemo_qos.xml" >"$qos"
grep -q "<address>${addr[ds]}</address><port>$ds_port</port>" "$qos" ||
  fail "could not point cdemo_ds_client at the test's discovery server"
profile=cdemo_lan
dds() { echo --domain "$domain" --qos-file "$qos" --participant-profile "$profile" --interface eth0; }

start() {  # name host program args...: a background process, logs in $work/name.err
  local name=$1 h=$2
  shift 2
  "$in_host" "$h" "$@" >"$work/$name.out" 2>"$work/$name.err" &
  pid_of[$name]=$!
}
stop() {  # name: SIGTERM, at most 10 s
  local p=${pid_of[$1]}
  kill -TERM "$p" 2>/dev/null || true
  for _ in $(seq 100); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
  kill -KILL "$p" 2>/dev/null || true
  wait "$p" 2>/dev/null || true
  unset "pid_of[$1]"
}
wait_log() {  # name pattern seconds
  for _ in $(seq $(($3 * 10))); do
    grep -q "$2" "$work/$1.err" 2>/dev/null && return 0
    sleep 0.1
  done
  return 1
}
status_from() {  # host seconds: prints the store's state, sets status_rc
  set +e
  status_out=$(timeout 30 "$in_host" "$1" "$store_bin" $(dds) status --timeout "$2" 2>&1)
  status_rc=$?
  set -e
}
revision_now() {  # host: the store's revision as seen from there
  status_from "$1" 10
  [[ $status_rc -eq 0 ]] || fail "no healthy store seen from $1: $status_out"
  sed -n 's/.*revision \([0-9]*\),.*/\1/p' <<<"$status_out"
}
cache_revision() {  # robot cache file: its own "revision" (the top level's, indented 2)
  sed -n 's/^  "revision": *\([0-9]*\).*/\1/p' "$1" 2>/dev/null | head -1
}
wait_cache() {  # file revision seconds: until the cache holds at least that revision
  local r
  for _ in $(seq $(($3 * 10))); do
    r=$(cache_revision "$1")
    [[ -n "$r" && "$r" -ge "$2" ]] && return 0
    sleep 0.1
  done
  return 1
}
robot_run() {  # name host extra args...: a short robot run, results in $work/name.json
  local name=$1 h=$2
  shift 2
  timeout 60 "$in_host" "$h" "$robot_bin" --scenario "$src/scenarios/case1.yaml" \
    --trials 2 --no-plot --no-progress $(dds) --results "$work/$name.json" "$@" \
    >"$work/$name.out" 2>"$work/$name.err" || fail "robot run $name failed"
}
corrections_used() {  # results file: corrections used over its trials
  grep -o '"corrections_used": *[0-9]*' "$1" | awk -F: '{ n += $2 } END { print n + 0 }'
}
# The namespaces share one file system, so the CLI on the teacher's host finds the
# store's lock on --db and goes through the store over the network, as on the store host.
teacher_adds() {  # name: the teacher host adds the example corrections through the store
  timeout 60 "$in_host" teach "$store_bin" --db "$work/c.db" $(dds) --timeout-ms 15000 \
    import --teacher teach "$src/docs/examples/corrections.json" >"$work/$1.out" 2>"$work/$1.err" ||
    fail "the teacher's import $1 failed"
}

# ---------------------------------------------------------------- A. multicast
start store store "$store_bin" --db "$work/c.db" $(dds) serve
wait_log store "serving on DDS domain" 20 || fail "the store did not start"
start teacher teach "$station_bin" $(dds) --auto revise-all --teacher-id teach
wait_log teacher "answering headless" 20 || fail "the teacher station did not start"
robot_run r1_demo r1 --robot-id 1 --mode demo --deadline-ms 3000 --wait-teacher-ms 15000 \
  --wait-store-ms 10000 --cache "$work/r1.cache.json" --outbox "$work/r1.outbox"
grep -q "teacher teach revised" "$work/r1_demo.err" || fail "robot 1 was not taught"
stop teacher
rev_a=$(revision_now r2)
[[ $rev_a -ge 1 ]] || fail "robot 1's corrections did not reach the store (revision $rev_a)"
pass "multicast discovery: robot 1 taught by the teacher, store at revision $rev_a"
robot_run r2_use r2 --robot-id 2 --mode ha+cd --wait-store-ms 10000 --cache "$work/r2.cache.json"
grep -q "correction set at revision $rev_a" "$work/r2_use.err" ||
  fail "robot 2 did not catch up with the store at revision $rev_a"
used=$(corrections_used "$work/r2_use.json")
[[ $used -ge 1 ]] || fail "robot 2 used none of robot 1's corrections"
pass "robot 2 used $used of the corrections taught to robot 1"

# ---------------------------------------------------------------- B. partition
# A demo robot with no teacher waits out each deadline: long-lived, nearly idle.
start r2_live r2 "$robot_bin" --scenario "$src/scenarios/case1.yaml" --trials 100000 --no-plot \
  --no-progress $(dds) --robot-id 2 --mode demo --deadline-ms 1000 --demo-fallback corrected \
  --wait-teacher-ms 0 --wait-store-ms 10000 --cache "$work/r2.cache.json"
wait_log r2_live "correction set at revision $rev_a" 20 || fail "robot 2 (live) did not start"
link r2 down
status_from r2 2
[[ $status_rc -eq 2 ]] || fail "robot 2's host still reaches the store with its link down: $status_out"
teacher_adds partition_import
rev_b=$(revision_now teach)
sleep 2
[[ "$(cache_revision "$work/r2.cache.json")" -eq $rev_a ]] ||
  fail "robot 2 changed its set while partitioned"
kill -0 "${pid_of[r2_live]}" || fail "robot 2 stopped while partitioned"
link r2 up
heal=$(date +%s.%N)
wait_cache "$work/r2.cache.json" "$rev_b" 20 ||
  fail "robot 2 did not catch up after the partition (cache at $(cache_revision "$work/r2.cache.json"), store $rev_b)"
pass "robot 2 partitioned at revision $rev_a, caught up to $rev_b $(since "$heal") s after its link came back"

# ---------------------------------------------------------------- C. store cut off
link store down
robot_run r1_cached r1 --robot-id 1 --mode ha+cd --wait-store-ms 2000 --cache "$work/r1.cache.json"
grep -q "no corrections store reachable" "$work/r1_cached.err" ||
  fail "robot 1 reached a store that was cut off"
used=$(corrections_used "$work/r1_cached.json")
[[ $used -ge 1 ]] || fail "robot 1 used no corrections from its cache"
kill -0 "${pid_of[r2_live]}" || fail "robot 2 stopped while the store was cut off"
link store up
teacher_adds healed_import
rev_c=$(revision_now r1)
[[ $rev_c -gt $rev_b ]] || fail "no new revision after the store came back"
wait_cache "$work/r2.cache.json" "$rev_c" 20 ||
  fail "robot 2 did not follow the store after it came back (cache $(cache_revision "$work/r2.cache.json"), store $rev_c)"
pass "store cut off: robot 1 ran from its cache (used $used), robot 2 kept running and followed the store back to revision $rev_c"
stop r2_live

# ---------------------------------------------------------------- D. discovery server
stop store
for h in "${hosts[@]}"; do
  ip netns exec "$tag-$h" nft -f - <<'NFT'
table inet cdemo_test {
  chain out { type filter hook output priority 0; ip daddr 224.0.0.0/4 counter drop; }
  chain in { type filter hook input priority 0; ip daddr 224.0.0.0/4 counter drop; }
}
NFT
done
dropped() {  # host: multicast packets dropped so far
  ip netns exec "$tag-$1" nft list table inet cdemo_test |
    awk '{ for (i = 1; i < NF; ++i) if ($i == "packets") n += $(i + 1) } END { print n + 0 }'
}
start store store "$store_bin" --db "$work/c.db" $(dds) serve
wait_log store "serving on DDS domain" 20 || fail "the store did not restart"
status_from r2 4
[[ $status_rc -eq 2 ]] || fail "multicast is not blocked: cdemo_lan still finds the store ($status_out)"
[[ $(dropped store) -gt 0 && $(dropped r2) -gt 0 ]] || fail "nft dropped no multicast"
pass "multicast blocked: cdemo_lan finds no store; dropped $(dropped store) + $(dropped r2) multicast packets"
stop store
profile=cdemo_ds_client
start ds ds fast-discovery-server -i 0 -l "${addr[ds]}" -p "$ds_port"
start store store "$store_bin" --db "$work/c.db" $(dds) serve
wait_log store "serving on DDS domain" 20 || fail "the store did not start as a DS client"
robot_run r2_ds r2 --robot-id 2 --mode ha+cd --wait-store-ms 15000 --cache "$work/r2.cache.json"
grep -q "correction set at revision $rev_c" "$work/r2_ds.err" ||
  fail "robot 2 did not reach the store through the discovery server"
pass "discovery server with multicast blocked: robot 2 at revision $rev_c through it"
stop store
stop ds
echo "PASS: deploy_netns"
