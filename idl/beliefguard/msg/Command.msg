# arbiter -> agents, world: the approved joint action for step t with its decision report (same fields as Command.idl).
uint32 step
uint64 mission          # mission identity (64-bit digest of the model and safety-spec files): another mission's is dropped
uint32 joint_action
uint32[] local_actions  # each agent's local action index (agent order, the model file's numbering): execute yours
int32 proposed          # -1: no proposal arrived in time
float64 h
float64 margin
bool filtered
bool feasible
bool fallback           # the scenario's fallback was commanded (late / missing / inconsistent input)
string reason
builtin_interfaces/Time stamp  # when written (wall clock): set it, or leave it 0 for beliefguard's transport to stamp it
