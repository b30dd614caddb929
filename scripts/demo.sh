#!/usr/bin/env bash
# The main job: the paper's case study as a distributed mission — world, one agent per robot, a
# belief replica, the planner and the safety arbiter as separate processes over DDS on loopback
# (agents on Fast DDS, services on Cyclone DDS) — then the shipped two-robot MPOMDP over DDS the same
# way, and the same mission in one process (the shield in closed loop).
# Usage: scripts/demo.sh [SEED]   (outcome on stdout; picture in out/run/mission.svg)
set -euo pipefail
cd "$(dirname "$0")/.."
seed="${1:-10}"
./scripts/install-deps.sh >/dev/null
cmake --preset release >/dev/null
# Only what the main job runs: the command line and the five service programs (the tests and
# benchmarks are scripts/test.sh's).
cmake --build --preset release --target beliefguard beliefguard-world beliefguard-agent \
  beliefguard-belief beliefguard-planner beliefguard-arbiter >/dev/null
mkdir -p out
./build/release/services/beliefguard run --scenario deploy/scenarios/subt-12x12.yaml --seed "$seed" \
  --dds mixed --out out/run
echo "picture: out/run/mission.svg (the same mission in one process: beliefguard simulate --seed $seed --policy filter)"

echo
echo "== your own model over DDS: the shipped two-robot MPOMDP (deploy/models/two_lane.dpomdp) =="
./build/release/services/beliefguard run --model deploy/models/two_lane.dpomdp --spec deploy/models/two_lane-safety.yaml \
  --steps 16 --seed 3 --dds mixed --out out/two_lane

echo
echo "== the same mission in one process: the shield in closed loop (decision for decision as out/two_lane/decisions.jsonl) =="
./build/release/services/beliefguard shield deploy/models/two_lane.dpomdp \
  --spec deploy/models/two_lane-safety.yaml --closed-loop 16 --seed 3 --format table
