#!/usr/bin/env bash
# Resident memory of a running robot_agent (target: under 64 MB). Starts a store and a
# robot in ha+cd mode on a private DDS domain over loopback, samples VmRSS while the
# robot runs, and prints the peak (VmHWM) and the median of the samples.
# Usage: bench/robot_agent_memory.sh [build dir, default build/release]
set -euo pipefail
build=${1:-build/release}
domain=$((150 + $$ % 50))
work=$(mktemp -d)
trap 'kill "${store_pid:-0}" "${robot_pid:-0}" 2>/dev/null || true; wait 2>/dev/null || true; rm -rf "$work"' EXIT
"$build/corrections_store/corrections_store" --db "$work/c.db" --domain "$domain" --log-level warn &
store_pid=$!
sleep 1
"$build/robot_agent/app/robot_agent" --scenario scenarios/case1.yaml --trials 400 --mode ha+cd \
  --domain "$domain" --cache "$work/cache.json" --publish-results --no-progress \
  --plot "$work/p.png" --log-level warn >/dev/null &
robot_pid=$!
samples=()
peak=0
while kill -0 "$robot_pid" 2>/dev/null; do
  rss=$(awk '/VmRSS/{print $2}' "/proc/$robot_pid/status" 2>/dev/null || true)
  hwm=$(awk '/VmHWM/{print $2}' "/proc/$robot_pid/status" 2>/dev/null || true)
  [[ -n "$rss" ]] && samples+=("$rss")
  [[ -n "$hwm" && "$hwm" -gt "$peak" ]] && peak=$hwm
  sleep 0.1
done
wait "$robot_pid"
median=$(printf '%s\n' "${samples[@]}" | sort -n | awk '{a[NR]=$1} END{print a[int((NR+1)/2)]}')
echo "robot_agent ha+cd, 400 trials, ${#samples[@]} samples: median RSS $((median / 1024)) MB, peak (VmHWM) $((peak / 1024)) MB"
