# The soak scenario (`beliefguard soak`): the case study of subt-12x12.yaml with a 10 000-step limit.
# With seed 4 the filter keeps the Segway from the sample for the whole limit (`simulate`: timeout
# after 10 000 steps, 9 975 interventions): a long, real safety loop to kill processes under.
name: soak-12x12
size: [12, 12]
map: |
  ############
  #U.........#
  #FS........#
  #....##....#
  #....##....#
  #..........#
  #..###.....#
  #..........#
  #......#...#
  #......#...#
  #..........#
  ############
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
  step_limit: 10000
  fallback: stay,stay,stay
planner:
  passable_probability: 0.5
  sample_confidence: 0.3
