# dectiger (MADP): keep at least 25% belief on tiger-right.
alpha: 0.3
algorithm: filter
barrier:
  at_least: {states: [tiger-right], p: 0.25}
fallback: "listen,listen"
