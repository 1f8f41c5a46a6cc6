# Parameters of the success-rate monitor (aeq_ros monitor); these are its defaults.
# Use: ros2 run aeq_ros monitor --ros-args --params-file monitor.yaml
monitor:
  ros__parameters:
    window: 10                # episodes in the windowed success rate (the paper's sRate)
    log_every: 10             # log a line every this many episodes
    csv_path: ''              # write every episode to this CSV file (or append to its own); empty: none
    exit_when_done: false     # end once a run's last episode has come; code 1 if any never did
    run_tag: ''               # follow only runs whose id begins with this word and a dash; empty: every run
    min_rate_subscribers: 0   # start-up only: hold the episodes until this many aeq/success_rate subscribers came
