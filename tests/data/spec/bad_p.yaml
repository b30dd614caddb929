alpha: 0.3
barrier:
  all:
    - at_least: {states: [tiger-left], p: 0.2}
    - at_most:
        states: [s0, s1]
        p: 1.5
