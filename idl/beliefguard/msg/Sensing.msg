# world -> agent: the raw sensing of one robot at step t (same fields as Sensing.idl).
# kind 0 (flat model, .pomdp/.dpomdp): `observation` is set, position_reading 0 and the cell arrays empty;
# kind 1 (the grid case study): position_reading and the cell readings are set, `observation` 0.
uint32 step
uint32 agent
uint64 mission          # mission identity (64-bit digest of the model and safety-spec files): another mission's is dropped
uint8 kind              # 0 = flat model, 1 = grid
uint32 observation      # flat: this agent's local observation index in the model file's numbering; grid: 0
uint32 position_reading
uint32[] sample_cells
uint8[] sample_positive
uint32[] habitability_cells
uint8[] habitability_positive
builtin_interfaces/Time stamp  # when written (wall clock): set it, or leave it 0 for beliefguard's transport to stamp it
