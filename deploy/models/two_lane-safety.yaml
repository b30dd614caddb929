# two_lane-safety.yaml - the safety requirement for two_lane.dpomdp (written by make_two_lane.py).
# The ugv must be on the soft-ground cell with probability at most 5%: h(b) = 0.05 - P_b(ugv on hazard).
alpha: 0.3
lookahead: predicted
algorithm: filter
barrier:
  at_most:
    p: 0.05
    states: [u00_g01_h01, u00_g11_h11, u00_g02_h02, u00_g12_h12, u01_g01_h01, u01_g11_h11, u01_g02_h02, u01_g12_h12, u02_g01_h01, u02_g11_h11, u02_g02_h02, u02_g12_h12, u03_g01_h01, u03_g11_h11, u03_g02_h02, u03_g12_h12, u10_g01_h01, u10_g11_h11, u10_g02_h02, u10_g12_h12, u11_g01_h01, u11_g11_h11, u11_g02_h02, u11_g12_h12, u12_g01_h01, u12_g11_h11, u12_g02_h02, u12_g12_h12, u13_g01_h01, u13_g11_h11, u13_g02_h02, u13_g12_h12]
barriers:
  ugv:
    at_most:
      p: 0.05
      states: [u00_g01_h01, u00_g11_h11, u00_g02_h02, u00_g12_h12, u01_g01_h01, u01_g11_h11, u01_g02_h02, u01_g12_h12, u02_g01_h01, u02_g11_h11, u02_g02_h02, u02_g12_h12, u03_g01_h01, u03_g11_h11, u03_g02_h02, u03_g12_h12, u10_g01_h01, u10_g11_h11, u10_g02_h02, u10_g12_h12, u11_g01_h01, u11_g11_h11, u11_g02_h02, u11_g12_h12, u12_g01_h01, u12_g11_h11, u12_g02_h02, u12_g12_h12, u13_g01_h01, u13_g11_h11, u13_g02_h02, u13_g12_h12]
fallback: "stay,stay"
