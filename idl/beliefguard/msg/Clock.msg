# world -> every process: the mission's step clock (same fields as Clock.idl).
uint64 mission          # the world's mission identity (a process of another one reads only REFUSED)
uint8 event             # 0 STEP: step `step` is open; 1 END: over after `step` steps; 2 REFUSED: see `process`
uint32 step             # STEP: the step opened; END: the number of steps
uint8 outcome           # END: 0 completed, 1 success, 2 failure, 3 timeout, 4 aborted
string process          # REFUSED: the process refused (it was started with other model or spec files)
uint64 theirs           # REFUSED: that process's mission identity
uint64[] agent_incarnations  # STEP: per agent (agent order), the incarnation the step is open to (0: none heard)
builtin_interfaces/Time stamp  # when written (wall clock): set it, or leave it 0 for beliefguard's transport to stamp it
