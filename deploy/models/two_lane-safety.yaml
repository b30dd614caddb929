# two_lane-safety.yaml - the safety requirement for two_lane.dpomdp (written by make_two_lane.py).
# The ugv must be on the soft-ground cell with probability at most 5%: h(b) = 0.05 - P_b(ugv on hazard).
# State names are u<uav cell>_g<ugv cell>_h<hazard cell> (lane, column); u* is every uav cell.
alpha: 0.3
lookahead: predicted
algorithm: filter
barrier:
  at_most:
    p: 0.05
    states: &ugv_on_soft_ground [u*_g01_h01, u*_g11_h11, u*_g02_h02, u*_g12_h12]
barriers:
  ugv:
    at_most:
      p: 0.05
      states: *ugv_on_soft_ground
fallback: "stay,stay"
