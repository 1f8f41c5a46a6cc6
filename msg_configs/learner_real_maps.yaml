# The learner for real robot maps (nav2 maps at 0.05 m, 10^4 to 10^6 cells), without tuning:
# prioritized sweeping over the moves the agent tried, from optimistic obstacle-free values
# (docs/real_maps.md). gamma and the episode budget come from the planning grid's size, and the
# log says what was chosen; training stops once the greedy path is certain and converged, or
# after max_training_s with the best path found so far.
learner:
  ros__parameters:
    algorithm: prioritized_sweeping
    derive_from_map: true
    planning_steps: 0          # back every change up until nothing changes
    max_training_s: 60.0
    robot_radius: 0.0          # your robot's radius in metres (e.g. 0.15 for a TurtleBot3)
    planning_resolution: 0.0   # 0: the map's own; e.g. 0.1 plans on 2 x 2 cells of a 0.05 m map
    warm_start: false          # a new map restarts cold: the model belongs to the old one
