alpha: 0.3                # α(r) = alpha·r
lookahead: predicted      # predicted | worst_case | paper
algorithm: greedy         # greedy | per-agent | filter
barrier:                  # used by greedy and filter
  all:
    - at_least: {states: [tiger-left], p: 0.2}
    - any:
        - at_most: {states: [3, 4], p: 0.1}   # names or indices
        - not: {at_least: {states: [s1], p: 0.5}}
barriers:                 # used by per-agent: one expression per agent name (or index)
  agent0: {at_least: {states: [s0], p: 0.3}}
fallback: "listen,listen" # optional joint action
