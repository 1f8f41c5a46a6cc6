# Parameters of the learner (aeq_ros learner); these are its defaults, the paper's constants.
# Use: ros2 run aeq_ros learner --ros-args --params-file learner.yaml
learner:
  ros__parameters:
    algorithm: aeq            # aeq, qlearning, sarsa, dyna_aeq or prioritized_sweeping
    schedule: ''              # exploration schedule (aeq, linear, constant, greedy); '' the algorithm's own
    episodes: 300             # training episodes in a run (the paper's Tmax)
    seed: 0                   # same seed, same Q-table and path
    gamma: 0.9                # discount factor
    alpha_start: 0.3          # learning rate at the first episode (decays linearly)
    alpha_end: 0.1            # learning rate at the last episode
    T1: 100                   # episodes of AEQ stage 1 (exploration)
    T2: 100                   # episodes of AEQ stage 2 (explore while exploiting)
    T3: 100                   # episodes of AEQ stage 3 (exploitation)
    step1: 0.4                # AEQ stage step sizes; step1 + step2 + step3 must be 1
    step2: 0.2
    step3: 0.4
    rate: 0.4                 # AEQ stage 2 speeds up while sRate exceeds this rate
    success_window: 10        # episodes in sRate, the recent success rate
    epsilon: 0.9              # greedy probability of the constant schedule
    max_steps: 0              # step cap of an episode; 0 means rows * cols
    convergence_window: 20    # converged once the greedy path stays the same this many episodes
    planning_steps: 10        # dyna_aeq: simulated updates after each real step;
                              # prioritized_sweeping: states backed up per step (0: all)
    q_init: 0.0               # initial value of every Q-table entry
    unknown_is_free: false    # treat unknown map cells (-1) as free
    robot_radius: 0.0         # metres; cells this close to an obstacle are blocked (0: none)
    planning_resolution: 0.0  # metres per planning cell; 0: the map's own
    derive_from_map: false    # derive gamma and the episode budget from the grid's size
    max_training_s: 0.0       # end training after this long, with the best path; 0: no limit
    connectivity: 4           # moves from a cell: 4, or 8 with diagonals (go_explore only)
    inflation_radius: 0.0     # metres of nav2 inflation costs (go_explore only); 0: none
    cost_scaling_factor: 3.0  # nav2's: how fast the cost falls past robot_radius
    cost_travel_multiplier: 2.0  # a move costs its length x (1 + this x cost / 252)
    collision_ends_episode: true  # a collision ends the episode (the paper's reading)
    progress_period_s: 5.0    # seconds between progress lines in the log
    episode_period_s: 0.0     # seconds between episodes, to watch in RViz; 0: as fast as it can
    exit_when_done: false     # end the node once training has finished
    min_episode_subscribers: 0  # wait for this many aeq/episode subscribers before training
    occupied_from: 50         # map cells with at least this value are obstacles
