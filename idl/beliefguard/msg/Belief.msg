# belief replica -> planner, arbiter: b^t, the grid's factors flattened in robot order
# (position of robot 0..robots-1, then habitability, then sample; each `cells` long). Same fields as Belief.idl.
uint32 step
int32 last_command      # joint action a^{t-1} consumed (-1 at t = 0)
uint32 replica
uint32 cells
uint32 robots
float64[] values        # (robots + 2) * cells
uint64 digest           # FNV-1a 64 of the bytes of `values`
