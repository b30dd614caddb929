# planner (or an outside ROS 2 planner) -> arbiter: the nominal joint action for step t (same fields as Proposal.idl).
uint32 step
uint32 joint_action
string source
