# Keep at least 30% belief that the tiger is on the right, decaying at most 20% per step.
alpha: 0.2
lookahead: predicted
algorithm: greedy
barrier:
  at_least: {states: [tiger-right], p: 0.3}
