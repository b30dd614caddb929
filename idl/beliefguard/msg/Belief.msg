# belief replica -> planner, arbiter: b^t. Grid: the factors flattened in robot order
# (position of robot 0..robots-1, then habitability, then sample; each `cells` long). Flat model (.pomdp/.dpomdp):
# the joint belief over the model's states in file order, cells = robots = 0. Same fields as Belief.idl.
uint32 step
uint64 mission          # mission identity (64-bit digest of the model and safety-spec files): another mission's is dropped
int32 last_command      # joint action a^{t-1} consumed (-1 at t = 0)
uint32 replica
uint32 cells
uint32 robots
float64[] values        # grid: (robots + 2) * cells; flat model: one per state
uint64 digest           # belief_digest(values), transport.hpp: 4-lane multiply-xor over the doubles' bits
builtin_interfaces/Time stamp  # when written (wall clock): set it, or leave it 0 for beliefguard's transport to stamp it
