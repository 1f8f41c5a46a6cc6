# The learner for larger random-obstacle maps (25 x 25 to 100 x 100): Dyna-Q planning with
# admissible optimistic values (q_init = 0.2 / (1 - gamma), above any return), a learning rate
# of 1 (the grid is deterministic) and two-episode stages. docs/results/table.md's scaling table
# measures it; for maze-like maps use gamma 0.99 with q_init 20.
learner:
  ros__parameters:
    algorithm: dyna_aeq
    planning_steps: 10
    q_init: 2.0
    alpha_start: 1.0
    alpha_end: 1.0
    T1: 2
    T2: 2
    T3: 2
    warm_start: false          # optimistic values explore better than an old table (docs/results)
