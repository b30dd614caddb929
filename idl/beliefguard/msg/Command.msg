# arbiter -> agents, world: the approved joint action for step t with its decision report (same fields as Command.idl).
uint32 step
uint32 joint_action
int32 proposed          # -1: no proposal arrived in time
float64 h
float64 margin
bool filtered
bool feasible
bool fallback           # the scenario's fallback was commanded (late / missing / inconsistent input)
string reason
