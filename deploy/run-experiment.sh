#!/usr/bin/env bash
# The main job: installs what is missing, builds (Release), and runs the paper's
# experiment end to end over DDS. Arguments go to cdemo_experiment (see --help).
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release
exec build/release/deploy/experiment/cdemo_experiment "$@"
