# agent -> world: the action a robot executed for step t (same fields as Actuation.idl).
uint32 step
uint64 mission          # mission identity (64-bit digest of the model and safety-spec files): another mission's is dropped
uint32 agent
uint32 action           # the local action index it executed (grid: 0..4 = stay, north, south, east, west)
uint64 incarnation      # your heartbeat's incarnation (the world takes the one its clock opened the step to)
builtin_interfaces/Time stamp  # when written (wall clock): set it, or leave it 0 for beliefguard's transport to stamp it
