#!/usr/bin/env bash
# One bounded libFuzzer run, as ctest runs it (label `fuzz`, docs/store.md "Fuzzing").
# Usage: run_fuzzer.sh FUZZER SEED_DIR WORK_DIR SECONDS
# Starts from a fresh copy of SEED_DIR in WORK_DIR/corpus (the source tree is never
# written), keeps findings in WORK_DIR/artifacts, the whole log in WORK_DIR/fuzz.log
# and the figures (runs, exec/s, coverage, corpus size) in WORK_DIR/summary.txt.
# Fails when libFuzzer reports a crash, a leak, a timeout or too much memory.
# CDEMO_FUZZ_SEED picks libFuzzer's seed (default 1, so reruns take the same path
# as far as the time allows).
set -euo pipefail

if (($# != 4)); then
  echo "usage: $0 FUZZER SEED_DIR WORK_DIR SECONDS" >&2
  exit 2
fi
fuzzer=$1 seeds=$2 work=$3 seconds=$4
name=$(basename "$fuzzer")
[[ -x "$fuzzer" ]] || { echo "$name: no fuzzer at $fuzzer" >&2; exit 2; }
[[ -d "$seeds" ]] || { echo "$name: no seed corpus at $seeds" >&2; exit 2; }

rm -rf "$work"
mkdir -p "$work/corpus" "$work/artifacts"
cp "$seeds"/* "$work/corpus/"
seed_count=$(find "$work/corpus" -type f | wc -l)

# -timeout: one input taking 10 s is a hang, not slowness of a busy machine.
# -rss_limit_mb also caps a single malloc (malloc_limit_mb defaults to it), so a
# sample claiming a huge sequence that the store would allocate counts as a finding.
rc=0
"$fuzzer" \
  -max_total_time="$seconds" \
  -timeout=10 \
  -rss_limit_mb=1024 \
  -seed="${CDEMO_FUZZ_SEED:-1}" \
  -print_final_stats=1 \
  -artifact_prefix="$work/artifacts/" \
  "$work/corpus" >"$work/fuzz.log" 2>&1 || rc=$?

findings=$(find "$work/artifacts" -type f | wc -l)
corpus_count=$(find "$work/corpus" -type f | wc -l)
done_line=$(grep -E '^#[0-9]+[[:space:]]+DONE' "$work/fuzz.log" | tail -n 1 || true)
{
  echo "$name: exit $rc, ${seconds}s, seeds $seed_count -> corpus $corpus_count, findings $findings"
  echo "$name: ${done_line:-no DONE line}"
  grep -E '^stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)' "$work/fuzz.log" |
    sed "s/^/$name: /" || true
} | tee "$work/summary.txt"

if ((rc != 0 || findings != 0)); then
  echo "$name: FAILED; last lines of $work/fuzz.log:" >&2
  tail -n 80 "$work/fuzz.log" >&2
  for artifact in "$work/artifacts"/*; do
    [[ -f "$artifact" ]] || continue
    echo "$name: finding $artifact; reproduce with: $fuzzer $artifact" >&2
  done
  exit 1
fi
