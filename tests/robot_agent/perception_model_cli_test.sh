#!/usr/bin/env bash
# cdemo_perception_model as docs/simulation.md runs it: a (small) measurement, the model
# as C++, the validation against the cameras, and bad input refused by name.
set -euo pipefail
tool=$1
source_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cases=("$source_dir/scenarios/case1.yaml" "$source_dir/scenarios/case2.yaml")
"$tool" --ball-samples 300 --scans 30 --log-level warn "${cases[@]}" >"$work/table.md"
grep -q '^| top | 1.500 |' "$work/table.md" || { echo "no ball table:"; cat "$work/table.md"; exit 1; }
grep -q '^| model |' "$work/table.md" || { echo "no similarity row:"; cat "$work/table.md"; exit 1; }
"$tool" --ball-samples 300 --scans 30 --cpp --log-level warn "${cases[@]}" >"$work/model.cpp"
grep -q 'PerceptionErrorModel m;' "$work/model.cpp" || { echo "no C++:"; cat "$work/model.cpp"; exit 1; }
"$tool" --validate 3 --log-level warn "$source_dir/scenarios/case2.yaml" >"$work/valid.md"
grep -q '^| case2 | slot 10 first |' "$work/valid.md" || { echo "no validation:"; cat "$work/valid.md"; exit 1; }
if "$tool" --log-level warn /nonexistent/x.yaml >"$work/bad.txt" 2>&1; then
  echo "a missing layout exited 0"; exit 1
fi
grep -q '/nonexistent/x.yaml' "$work/bad.txt" || { echo "error does not name the file:"; cat "$work/bad.txt"; exit 1; }
if "$tool" --validate 1 "${cases[@]}" >"$work/bad2.txt" 2>&1; then
  echo "--validate 1 exited 0"; exit 1
fi
"$tool" --help | grep -q -- '--validate'
echo "perception_model CLI ok"
