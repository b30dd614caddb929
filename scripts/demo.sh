#!/usr/bin/env bash
# The main job (until the distributed mission lands): the shield in closed loop on the shipped
# two-robot model, printed as a table, with the unshielded nominal planner compared on the same seed.
# Usage: scripts/demo.sh [SEED] [STEPS]
set -euo pipefail
cd "$(dirname "$0")/.."
seed="${1:-3}"
steps="${2:-16}"
./scripts/install-deps.sh >/dev/null
cmake --preset release >/dev/null
cmake --build --preset release --target beliefguard >/dev/null
./build/release/services/beliefguard check-model deploy/models/two_lane.dpomdp
echo
./build/release/services/beliefguard shield deploy/models/two_lane.dpomdp \
  --spec deploy/models/two_lane-safety.yaml --closed-loop "$steps" --seed "$seed" --format table
