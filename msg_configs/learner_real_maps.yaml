# The learner for real robot maps (nav2 maps at 0.03 to 0.05 m, 10^4 to 10^6 cells), without
# tuning: go_explore, which returns to the most promising cell it has reached and tries the moves
# there, from optimistic obstacle-free costs (docs/real_maps.md). It ends on a path certain to be
# shortest, in about the time of a breadth-first search (make bench); or after max_training_s
# with the best path found so far (TIMEOUT on diagnostics when there is none). prioritized_sweeping,
# the learner before it, stays for comparison (algorithm: prioritized_sweeping, planning_steps: 0).
learner:
  ros__parameters:
    algorithm: go_explore
    derive_from_map: true      # the episode budget from the planning grid's size
    max_training_s: 60.0
    collision_ends_episode: false  # for prioritized_sweeping; go_explore never restarts anyway
    robot_radius: 0.0          # your robot's radius in metres (e.g. 0.15 for a TurtleBot3)
    planning_resolution: 0.0   # 0: the map's own; e.g. 0.1 plans on 2 x 2 cells of a 0.05 m map
    warm_start: false          # a new map restarts cold: the model belongs to the old one
