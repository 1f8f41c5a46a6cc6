# The fast learner for small maps (about 12 x 12: the paper's scenes, small random maps and
# mazes): Dyna-Q planning on AEQ's schedule, shortened to one episode per stage, and optimistic
# initial values, so that unexplored actions look better than explored ones. docs/results/
# table.md measures it: the optimal path in 100/100 seeds on both scenes, median 10 and 8
# episodes to convergence against AEQ's 161 and 201.5. Chosen by the report's sweep on seeds
# 1000..1199. Use:
#   ros2 run aeq_ros learner --ros-args --params-file learner_dyna_fast.yaml
#   experiment --scene scene1 --algorithms dyna_aeq --params-file msg_configs/learner_dyna_fast.yaml
learner:
  ros__parameters:
    algorithm: dyna_aeq
    planning_steps: 2
    q_init: 0.75
    T1: 1
    T2: 1
    T3: 1
    # After a map change, a cold restart from the optimistic values re-converges faster (median
    # 13 episodes on scene1) than a warm one from the old, pessimistic table (52): docs/results.
    warm_start: false
