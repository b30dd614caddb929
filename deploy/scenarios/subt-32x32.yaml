# The case study (§V, docs/design.md §2) on a 32×32 building of six rooms joined by doorways: a UAV and a Flipper scout for a Segway that must reach
# the sample without entering uninhabitable ground, with P(Segway's cell habitable) ≥ 0.95.
# Map: '#' wall, '.' free, one letter per robot start (U = uav, F = flipper, S = segway).
name: subt-32x32
size: [32, 32]
map: |
  ################################
  #U........#..........#.........#
  #FS.......#..........#.........#
  #.........#..........#.........#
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
  - name: uav
    role: scout
    start: U
    sensors:
      sample: {radius: 2, hit: 0.9, false_alarm: 0.05}
      habitability: {radius: 2, accuracy: 0.65}
  - name: flipper
    role: scout
    start: F
    sensors:
      habitability: {radius: 1, accuracy: 0.95}
      sample: {radius: 1, hit: 0.6, false_alarm: 0.1}
  - name: segway
    role: carrier
    start: S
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
  threshold: 0.95          # h(b) = P(Segway's cell habitable) − 0.95
  alpha: 0.5               # α(r) = 0.5·r: at 0.3 a cell with two uninhabitable neighbours cannot be entered
  lookahead: predicted
mission:
  step_limit: 800
  fallback: stay,stay,stay
planner:
  passable_probability: 0.5
  sample_confidence: 0.3
