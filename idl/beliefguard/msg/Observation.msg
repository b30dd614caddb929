# agent -> belief replicas: the local observation z_i^t (same fields as Observation.idl).
uint32 step
uint32 agent
uint32 position_reading
uint32[] sample_cells
uint8[] sample_positive
uint32[] habitability_cells
uint8[] habitability_positive
