# A SubT team of six on the 32×32 building of subt-32x32.yaml: two UAVs explore for the sample,
# two Flippers scout the ground ahead of two Segways, and each Segway has its own barrier
# h_k(b) = P(Segway k's cell habitable) − 0.95 (Algorithm 2: an action is admissible only if it is
# for both). 5^6 = 15 625 joint actions, decided by the factored search (docs/design.md §1).
# Map: '#' wall, '.' free, one letter per robot start (U, V uavs; F, G flippers; S, T segways).
name: subt-team-6
size: [32, 32]
map: |
  ################################
  #UV.......#..........#.........#
  #FST......#..........#.........#
  #G........#..........#.........#
  #.........#....#.....#.........#
  #..............#.....#.........#
  #....................#.........#
  #.........#..........#.........#
  #.........#..........#....##...#
  #....##...#..........#.........#
  #.........#..........#.........#
  #.........#..........#.........#
  #.........#....................#
  #.........#....................#
  #.........#..........#.........#
  #.........#..........#.........#
  ####..#########..##########..###
  #.........#..........#.........#
  #.........#..........#.........#
  #.........#..........#.........#
  #....................#.........#
  #....................#.........#
  #.........#..........#....#....#
  #.........#..........#....#....#
  #....##...#..........#.........#
  #.........#..........#.........#
  #.........#....................#
  #.........#....##..............#
  #.........#..........#.........#
  #.........#..........#.........#
  #.........#..........#.........#
  ################################
robots:
  - name: uav_1
    role: scout
    start: U
    sensors:
      sample: {radius: 2, hit: 0.9, false_alarm: 0.05}
      habitability: {radius: 2, accuracy: 0.65}
  - name: uav_2
    role: scout
    start: V
    sensors:
      sample: {radius: 2, hit: 0.9, false_alarm: 0.05}
      habitability: {radius: 2, accuracy: 0.65}
  - name: flipper_1
    role: scout
    start: F
    sensors:
      habitability: {radius: 1, accuracy: 0.95}
      sample: {radius: 1, hit: 0.6, false_alarm: 0.1}
  - name: flipper_2
    role: scout
    start: G
    sensors:
      habitability: {radius: 1, accuracy: 0.95}
      sample: {radius: 1, hit: 0.6, false_alarm: 0.1}
  - name: segway_a
    role: carrier
    start: S
  - name: segway_b
    role: carrier
    start: T
motion:
  move_success: 0.9        # else one of the 8 cells around the intended one, equally likely
position_sensor:
  accuracy: 0.8            # else a uniformly drawn neighbour of the true cell
priors:
  habitability: 0.5        # every free cell but the start cells (known habitable)
world:
  habitable_fraction: 0.9  # ground truth only: each free cell habitable with this probability
rewards:
  habitability_information: 1
  sample_information: 4
  carrier_sample: 10
  carrier_progress: 2
  carrier_danger: 2
safety:
  threshold: 0.95          # h_k(b) = P(carrier k's cell habitable) − 0.95, one per carrier
  alpha: 0.5               # α(r) = 0.5·r: at 0.3 a cell with two uninhabitable neighbours cannot be entered
  lookahead: predicted
mission:
  step_limit: 400
  fallback: stay,stay,stay,stay,stay,stay
planner:
  passable_probability: 0.5
  sample_confidence: 0.3
