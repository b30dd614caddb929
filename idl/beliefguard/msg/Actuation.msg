# agent -> world: the move a robot executed for step t (same fields as Actuation.idl).
uint32 step
uint32 agent
uint8 move
