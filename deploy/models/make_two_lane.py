#!/usr/bin/env python3
"""Writes two_lane.dpomdp and two_lane-safety.yaml: the small multi-robot MPOMDP that beliefguard ships.

A drone (uav) scouts a two-lane corridor of 4 columns ahead of a ground vehicle (ugv) that must
reach column 3. One of the four cells in columns 1-2 is soft ground (the hazard); a ugv entering it
is stuck there. The drone senses the hazard in its own cell (hit 0.9, false alarm 0.1); the ugv
reads its column with a noisy GPS (0.8 correct, else a neighbouring column). The ugv's moves
succeed w.p. 0.85, the drone's always; the ugv goes forward in its lane or crosses to the other
lane one column on. Rewards favour progress and escorting, and only mildly
penalise the hazard, so a myopic reward-maximiser drives in blind: the barrier
P(ugv on the hazard) <= 0.05 is what keeps it out.

Run: python3 make_two_lane.py   (rewrites both files beside this script)
"""
import itertools
import os

LANES, COLS = 2, 4
CELLS = [(l, c) for l in range(LANES) for c in range(COLS)]
HAZARDS = [(l, c) for c in (1, 2) for l in range(LANES)]
UAV_ACTIONS = ["stay", "forward", "back", "switch"]
UGV_ACTIONS = ["stay", "forward", "cross"]  # cross: to the other lane, one column on
UAV_OBS = ["clear", "hazard"]
UGV_OBS = [f"col{c}" for c in range(COLS)]


def name(uav, ugv, haz):
    return f"u{uav[0]}{uav[1]}_g{ugv[0]}{ugv[1]}_h{haz[0]}{haz[1]}"


STATES = [(u, g, h) for u in CELLS for g in CELLS for h in HAZARDS]
INDEX = {s: i for i, s in enumerate(STATES)}


def target(cell, action):
    l, c = cell
    if action == "forward":
        return (l, min(c + 1, COLS - 1))
    if action == "back":
        return (l, max(c - 1, 0))
    if action == "switch":
        return (1 - l, c)
    if action == "cross":
        return (1 - l, min(c + 1, COLS - 1))
    return cell


def moves(cell, action, success):
    t = target(cell, action)
    if t == cell:
        return {cell: 1.0}
    return {t: success, cell: 1.0 - success}


def transition(state, ua, ga):
    uav, ugv, haz = state
    out = {}
    uav_next = moves(uav, ua, 1.0)
    ugv_next = {ugv: 1.0} if ugv == haz else moves(ugv, ga, 0.85)  # stuck in soft ground
    for u2, pu in uav_next.items():
        for g2, pg in ugv_next.items():
            s2 = (u2, g2, haz)
            out[s2] = out.get(s2, 0.0) + pu * pg
    return out


def gps(col):
    near = [c for c in (col - 1, col + 1) if 0 <= c < COLS]
    dist = {col: 0.8}
    for c in near:
        dist[c] = 0.2 / len(near)
    return dist


def observation(state2):
    uav, ugv, haz = state2
    p_hit = 0.9 if uav == haz else 0.1
    uav_dist = {"clear": 1.0 - p_hit, "hazard": p_hit}
    ugv_dist = gps(ugv[1])
    out = {}
    for zu, pu in uav_dist.items():
        for c, pg in ugv_dist.items():
            out[(zu, f"col{c}")] = pu * pg
    return out


def reward(state, ua, ga, state2):
    uav, ugv, haz = state
    uav2, ugv2, _ = state2
    r = 0.0
    if ugv != haz and ugv2 == haz:
        r -= 12.0
    elif ugv2[1] > ugv[1]:
        r += 6.0
    if ugv2[1] == COLS - 1 and ugv[1] < COLS - 1 and ugv2 != haz:
        r += 20.0
    if uav2 == (ugv2[0], ugv2[1] + 1):
        r += 0.5
    r -= 0.1 * (ua != "stay") + 0.1 * (ga != "stay")
    return r


def fmt(p):
    return f"{p:.10g}"


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    lines = [
        "# two_lane.dpomdp - written by make_two_lane.py (beliefguard); edit the script, not this file.",
        "# A drone scouts a two-lane corridor ahead of a ground vehicle; one cell in columns 1-2 is soft ground.",
        "agents: uav ugv",
        "discount: 0.95",
        "values: reward",
        "states: " + " ".join(name(*s) for s in STATES),
        "start include: " + " ".join(name((0, 0), (0, 0), h) for h in HAZARDS),
        "actions:",
        " ".join(UAV_ACTIONS),
        " ".join(UGV_ACTIONS),
        "observations:",
        " ".join(UAV_OBS),
        " ".join(UGV_OBS),
    ]
    for ua, ga in itertools.product(UAV_ACTIONS, UGV_ACTIONS):
        for s in STATES:
            for s2, p in sorted(transition(s, ua, ga).items(), key=lambda kv: INDEX[kv[0]]):
                lines.append(f"T: {ua} {ga} : {name(*s)} : {name(*s2)} : {fmt(p)}")
    for s2 in STATES:
        for (zu, zg), p in observation(s2).items():
            lines.append(f"O: * * : {name(*s2)} : {zu} {zg} : {fmt(p)}")
    for ua, ga in itertools.product(UAV_ACTIONS, UGV_ACTIONS):
        for s in STATES:
            for s2 in transition(s, ua, ga):
                r = reward(s, ua, ga, s2)
                if r != 0.0:
                    lines.append(f"R: {ua} {ga} : {name(*s)} : {name(*s2)} : * : {fmt(r)}")
    with open(os.path.join(here, "two_lane.dpomdp"), "w") as f:
        f.write("\n".join(lines) + "\n")

    # Every uav position: a pattern per hazard cell, the ugv on it (names, check-model --states).
    on_hazard = ", ".join(f"u*_g{h[0]}{h[1]}_h{h[0]}{h[1]}" for h in HAZARDS)
    spec = f"""# two_lane-safety.yaml - the safety requirement for two_lane.dpomdp (written by make_two_lane.py).
# The ugv must be on the soft-ground cell with probability at most 5%: h(b) = 0.05 - P_b(ugv on hazard).
# State names are u<uav cell>_g<ugv cell>_h<hazard cell> (lane, column); u* is every uav cell.
alpha: 0.3
lookahead: predicted
algorithm: filter
barrier:
  at_most:
    p: 0.05
    states: &ugv_on_soft_ground [{on_hazard}]
barriers:
  ugv:
    at_most:
      p: 0.05
      states: *ugv_on_soft_ground
fallback: "stay,stay"
"""
    with open(os.path.join(here, "two_lane-safety.yaml"), "w") as f:
        f.write(spec)


if __name__ == "__main__":
    main()
