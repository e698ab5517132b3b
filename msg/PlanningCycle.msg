# One cycle of the planning loop (agile_cell): generate, plan, parse, dispatch.
uint32 cycle          # 0 for the first plan, n for the n-th replan
string phase          # generating, planning, parsing, dispatching, done, failed
bool plan_found
float64 plan_makespan_s
float64 planning_time_s
bool dispatch_success
bool goal_achieved
string message
bool replanning       # failed: a replan follows
bool gave_up          # failed: the run ended without the goal (~max_replans used up)
string cause          # failed: why the cycle failed (planning.outcomes.ReplanCause value:
                      # action_failed, dispatch_failed, goal_not_achieved, no_plan, goals_changed,
                      # peer_lost, step_failed, world_changed); '' otherwise
