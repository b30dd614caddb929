# planner (or an outside ROS 2 planner) -> arbiter: the nominal joint action for step t (same fields as Proposal.idl).
uint32 step
uint64 mission          # mission identity (64-bit digest of the model and safety-spec files): another mission's is dropped
uint32 joint_action
string source
builtin_interfaces/Time stamp  # when written (wall clock): set it, or leave it 0 for beliefguard's transport to stamp it
