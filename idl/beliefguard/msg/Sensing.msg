# world -> agent: the raw sensing of one robot at step t (same fields as Sensing.idl).
uint32 step
uint32 agent
uint32 position_reading
uint32[] sample_cells
uint8[] sample_positive
uint32[] habitability_cells
uint8[] habitability_positive
