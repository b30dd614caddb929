# every process -> the world, the arbiter, the agents: "I am up" (same fields as Heartbeat.idl).
uint64 mission          # the sender's mission identity: the world refuses another mission's process
string process          # the sender: world, agent-<name>, belief-<k>, planner, arbiter
uint8 state             # 0 READY: up, waiting for step 0; 1 ALIVE: running
uint64 incarnation      # random per process start, never 0: tells a restart from two live processes
builtin_interfaces/Time stamp  # when written (wall clock): set it, or leave it 0 for beliefguard's transport to stamp it
