alpha: 0.3
algorithm: per-agent
barrier:
  at_most: {states: [jammed], p: 0.5}
barriers:
  a: {at_most: {states: [jammed], p: 0.25}}
  1: {at_most: {states: [jammed], p: 0.6}}
