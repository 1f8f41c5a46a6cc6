# Parameters of the grid-map publisher (aeq_ros gridmap); these are its defaults.
# Use: ros2 run aeq_ros gridmap --ros-args --params-file gridmap.yaml
gridmap:
  ros__parameters:
    scene: scene1             # a built-in scene, a scene file, random:/maze:/office:/aisles: or a map YAML
    map_yaml: ''              # a map_server map YAML; wins over scene when set
    frame_id: map             # frame of the map, start and goal
    resolution: 1.0           # metres per cell of a scene
    origin: [0.0, 0.0, 0.0]   # map-frame [x, y, yaw] of a scene's bottom-left corner
    start: []                 # [x, y] of the start in metres; empty: the scene's S
    goal: []                  # [x, y] of the goal in metres; empty: the scene's G
    map_folder: ''            # start-up only: map files named at run time must lie in it; '': the start-up map's folder, else the working directory
