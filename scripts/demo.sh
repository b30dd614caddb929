#!/usr/bin/env bash
# The main job (until the distributed mission lands): the shield in closed loop on the shipped
# two-robot model, printed as a table, with the unshielded nominal planner compared on the same seed;
# then the grid case study (paper §V) under the safety filter, with its picture in out/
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

# The paper's case study (§V) in one process: the default 12×12 mission under the safety filter,
# with the paper's figures 3–4 as an SVG picture.
mkdir -p out
echo
./build/release/services/beliefguard simulate --scenario deploy/scenarios/subt-12x12.yaml \
  --seed 10 --policy filter --svg out/mission-filter-seed10.svg
