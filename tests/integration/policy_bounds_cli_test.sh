#!/usr/bin/env bash
# cdemo_policy_bounds as a user runs it: the table on a shipped layout, and a missing
# scenario refused by name with a non-zero exit.
set -euo pipefail
tool=$1
source_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$tool" --trials 20 --log-level warn "$source_dir/scenarios/case2.yaml" >"$work/out.txt"
grep -q '^HA ' "$work/out.txt" || { echo "no HA row:"; cat "$work/out.txt"; exit 1; }
grep -q 'after a first dribble to slot' "$work/out.txt" || { echo "no coverage:"; cat "$work/out.txt"; exit 1; }
if "$tool" --log-level warn /nonexistent/x.yaml >"$work/bad.txt" 2>&1; then
  echo "a missing scenario exited 0"; exit 1
fi
grep -q '/nonexistent/x.yaml' "$work/bad.txt" || { echo "error does not name the file:"; cat "$work/bad.txt"; exit 1; }
"$tool" --help | grep -q -- '--trials'
echo "policy_bounds CLI ok"
