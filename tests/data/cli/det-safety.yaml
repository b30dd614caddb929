alpha: 0.5
lookahead: paper
algorithm: greedy
barrier:
  at_least: {states: [red], p: 0.5}
