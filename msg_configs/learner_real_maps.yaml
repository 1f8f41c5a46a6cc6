# The learner for real robot maps (nav2 maps at 0.03 to 0.05 m, 10^4 to 10^7 cells), without
# tuning: goal_tree, which learns each cell's least cost to the goal backwards from the goal,
# aimed at the start, and keeps what it learned across requests: a start moved along the plan is
# answered from it, any other extends the search, and a changed map is repaired where it changed
# (docs/real_maps.md, "The goal-rooted learner"). It plans as nav2's grid planners do: 8-connected
# (no corner cutting) on the inflation layer's costs, so plans keep off walls where there is
# room, and every plan is certain to be least-cost; or after max_training_s with no plan (TIMEOUT
# on diagnostics). go_explore (algorithm: go_explore), the forward learner before it, and
# prioritized_sweeping (algorithm: prioritized_sweeping, planning_steps: 0, connectivity: 4,
# inflation_radius: 0.0) stay for comparison.
# Keyed /** so that one file serves the learner and nav2's planner_server (aeq_ros's planner,
# whose defaults are these settings, with max_training_s 5.0 a goal): both read every key.
/**:
  ros__parameters:
    algorithm: goal_tree
    derive_from_map: true      # the episode budget from the planning grid's size
    max_training_s: 60.0
    connectivity: 8            # diagonals too; 4 gives the paper's moves
    inflation_radius: 0.55     # nav2's defaults: costs within 0.55 m of an obstacle ...
    cost_scaling_factor: 3.0   # ... falling by e^-3 a metre past robot_radius ...
    cost_travel_multiplier: 2.0  # ... and a move costs up to 3 times its length near walls
    collision_ends_episode: false  # for prioritized_sweeping; go_explore never restarts anyway
    robot_radius: 0.0          # your robot's radius in metres (e.g. 0.15 for a TurtleBot3)
    planning_resolution: 0.0   # 0: the map's own; e.g. 0.1 plans on 2 x 2 cells of a 0.05 m map
