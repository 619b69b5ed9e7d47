# One small tall-spindle tree in front of the robot: the fastest scenario, used by `tools/run`.
name: quickstart
seed: 7
episodes: 1
orchard:
  architecture: tall_spindle
  trees: 1
  tree:
    height_m: [2.6, 2.8]
    laterals_min: 10
    laterals_max: 12
  fruit:
    per_tree: 24
  leaves:
    per_metre: 100
robot:
  row_distance_m: 0.75
  arm_height_m: 1.2
perception:
  kind: oracle
strategy:
  kind: global_to_local
planner:
  name: RRTConnect
  # Bounded by iterations, with the clock as a backstop only: the same seed gives the same harvest
  # whatever the machine's load (a 1 s wall-clock limit alone moved a 10-episode count by up to 14).
  max_iterations: 20000
  time_limit_s: 30
map:
  # As in paper_fankhauser: 2 cm leaves leave the gripper its gaps between fruit and spurs.
  resolution: 0.02
