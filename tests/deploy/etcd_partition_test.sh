#!/usr/bin/env bash
# ctest deploy_etcd_partition: three etcd members (Debian's etcd-server), each in its own
# network namespace ("host"), joined by veth pairs to a bridge in a namespace of its own,
# and corrections_store --backend etcd run from a fourth host and from the members' own.
#   1. the cluster takes an import;
#   2. member 3's cable is pulled: from its own host (its endpoint only) a write commits
#      nothing (answered with the reason, non-zero exit) and `status` says the quorum
#      does not answer; the majority (members 1 and 2) takes more writes and `check` is ok;
#   3. the cable is back: member 3 catches up (a `check` through its endpoint alone sees
#      the majority's revision), and nothing it was asked while cut off was stored.
# Every wait is bounded; namespaces and processes go on every exit (trap).
# Seen failing with the client's ranges made serializable (a member answering from its
# own copy): the cut-off member's `status` said the quorum answers.
# Usage: etcd_partition_test.sh BUILD_DIR SOURCE_DIR DOMAIN ETCD. Exit 77 (skipped)
# where namespaces or veth pairs cannot be made, or ip, unshare or etcd are missing.
set -euo pipefail
build=$1
src=$2
domain=$3
etcd_bin=${4:-}
skip() {
  echo "SKIP: $*"
  exit 77
}
for tool in ip unshare; do
  command -v "$tool" >/dev/null || skip "$tool not found (deploy/install-deps.sh installs it)"
done
[[ -n "$etcd_bin" && -x "$etcd_bin" ]] || skip "etcd not found (deploy/install-deps.sh installs etcd-server)"
store_bin=$build/corrections_store/corrections_store
work=$(mktemp -d /tmp/cdemo_etcd_partition.XXXXXX)
tag=ce$$
hosts=(e1 e2 e3 gw)
declare -A addr=([e1]=10.78.0.11 [e2]=10.78.0.12 [e3]=10.78.0.13 [gw]=10.78.0.20)
declare -A pid_of=()
started=$(date +%s.%N)

cleanup() {
  local p ns
  for p in "${pid_of[@]}"; do kill -KILL "$p" 2>/dev/null || true; wait "$p" 2>/dev/null || true; done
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
  for f in "$work"/*.err "$work"/*.out; do
    [[ -e "$f" ]] || continue
    echo "--- $f"
    tail -6 "$f"
  done
  exit 1
}
since() { awk -v a="$1" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }'; }
pass() { echo "ok ($(since "$started") s): $*"; }

ip netns add "$tag-br" 2>"$work/netns.err" || skip "cannot create network namespaces: $(cat "$work/netns.err")"
ip -n "$tag-br" link add br0 type bridge 2>"$work/netns.err" ||
  skip "cannot create a bridge: $(cat "$work/netns.err")"
ip -n "$tag-br" link set br0 up
for h in "${hosts[@]}"; do
  ns=$tag-$h
  ip netns add "$ns"
  ip -n "$tag-br" link add "p-$h" type veth peer name eth0 netns "$ns" 2>"$work/netns.err" ||
    skip "cannot create veth pairs: $(cat "$work/netns.err")"
  ip -n "$tag-br" link set "p-$h" master br0 up
  ip -n "$ns" link set lo up
  ip -n "$ns" addr add "${addr[$h]}/24" dev eth0
  ip -n "$ns" link set eth0 up
  ip -n "$ns" route add 224.0.0.0/4 dev eth0
done
link() { ip -n "$tag-br" link set "p-$1" "$2"; }
in_host() {  # host program args...: in that host's namespace, with a private /dev/shm
  local ns=$tag-$1
  shift
  ip netns exec "$ns" unshare -m sh -c 'mount -t tmpfs cdemo_shm /dev/shm && exec "$@"' sh "$@"
}

cluster=""
for m in e1 e2 e3; do cluster+="${cluster:+,}$m=http://${addr[$m]}:2380"; done
for m in e1 e2 e3; do
  in_host "$m" "$etcd_bin" --name "$m" --data-dir "$work/data-$m" \
    --listen-client-urls "http://${addr[$m]}:2379" --advertise-client-urls "http://${addr[$m]}:2379" \
    --listen-peer-urls "http://${addr[$m]}:2380" --initial-advertise-peer-urls "http://${addr[$m]}:2380" \
    --initial-cluster "$cluster" --initial-cluster-state new --initial-cluster-token cdemo-part \
    --logger zap --log-level warn >"$work/$m.out" 2>"$work/$m.err" &
  pid_of[$m]=$!
done
all="${addr[e1]}:2379,${addr[e2]}:2379,${addr[e3]}:2379"
majority="${addr[e1]}:2379,${addr[e2]}:2379"
minority="${addr[e3]}:2379"
store() {  # host endpoints name args...: corrections_store --backend etcd there
  local host=$1 endpoints=$2 name=$3
  shift 3
  in_host "$host" "$store_bin" --backend etcd --etcd-endpoints "$endpoints" --etcd-prefix /team/ \
    --etcd-timeout-ms 1000 --domain "$domain" --probe-ms 0 "$@" >"$work/$name.out" 2>"$work/$name.err"
}
revision_of() { grep -o 'ok, revision [0-9]*' "$work/$1.out" | grep -o '[0-9]*$'; }

ready=""
for _ in $(seq 100); do
  store gw "$all" ready status --timeout 0.2 || true
  if grep -q "quorum answers" "$work/ready.out"; then ready=1; break; fi
  sleep 0.3
done
[[ -n "$ready" ]] || fail "the cluster did not become ready"
store gw "$all" import1 import --create --teacher t1 "$src/docs/examples/corrections.json" ||
  fail "the first import"
store gw "$all" check1 check || fail "check after the first import"
first=$(revision_of check1)
pass "3 members, first import at revision $first"

# 2. the minority.
link e3 down
cut_at=$(date +%s.%N)
if store e3 "$minority" cutoff_import import --teacher cut "$src/docs/examples/corrections.json"; then
  fail "a write through the cut-off member was acknowledged"
fi
store e3 "$minority" cutoff_status status --timeout 0.3 || true
grep -q "does NOT answer" "$work/cutoff_status.out" || fail "status on the cut-off member did not say the quorum is gone"
pass "the cut-off member committed nothing ($(since "$cut_at") s to refuse): $(grep -m1 -o 'not committed.*\|no quorum.*\|cannot open.*' "$work/cutoff_import.out" "$work/cutoff_import.err" | head -1 | cut -c1-120)"
store gw "$majority" import2 import --teacher t2 "$src/docs/examples/corrections.json" ||
  fail "the majority did not take a write"
store gw "$majority" check2 check || fail "check on the majority"
second=$(revision_of check2)
((second > first)) || fail "the majority's revision did not move ($first -> $second)"
pass "the majority went on to revision $second"

# 3. healed.
link e3 up
healed_at=$(date +%s.%N)
caught=""
for _ in $(seq 100); do
  if store e3 "$minority" check3 check && [[ "$(revision_of check3)" == "$second" ]]; then caught=1; break; fi
  sleep 0.3
done
[[ -n "$caught" ]] || fail "member 3 did not catch up to revision $second"
if grep -q "teacher 'cut'" <(store gw "$all" list_all list; cat "$work/list_all.out"); then
  fail "a write asked of the cut-off member was stored"
fi
pass "member 3 caught up to revision $second $(since "$healed_at") s after its cable came back; nothing of the cut-off writes stored"
