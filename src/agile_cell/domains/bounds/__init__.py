"""Lower bounds on the makespan of the cell's and the paper's problems, each tighter than the last:
``arm_work`` (the arm's unavoidable work and the last box's tail), ``belt_aware`` (the belt travel
the arm cannot hide), ``walk_aware`` (the arm's walk between places, by dynamic programming)."""
