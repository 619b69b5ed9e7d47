# A section of a modern tall-spindle apple orchard like the seed paper's field trials: three
# trees 1 m apart, about 3.2 m tall, ~70 fruit and ~1000 leaves per tree, the arm base 0.8 m
# from the trunk line (the base camera sits behind it, about 1 m from the canopy).
name: paper_fankhauser
seed: 2024
episodes: 1
orchard:
  architecture: tall_spindle
  trees: 3
  spacing_m: 1.0
  canopy_depth_m: 0.9
  tree:
    height_m: [3.0, 3.4]
    laterals_min: 24
    laterals_max: 30
    lateral_length_m: [0.3, 0.5]
  fruit:
    per_tree: 75
    diameter_m: [0.065, 0.085]
  leaves:
    per_metre: 120
robot:
  x_m: 0.0
  row_distance_m: 0.8
  arm_height_m: 1.3
perception:
  kind: a3n
strategy:
  kind: global_to_local
planner:
  name: RRTConnect
  # Bounded by iterations, with the clock as a backstop only: the same seed gives the same harvest
  # whatever the machine's load (a 1 s wall-clock limit alone moved a 10-episode count by up to 14).
  max_iterations: 20000
  time_limit_s: 30
map:
  # 2 cm rather than the paper's 5 cm: coarse leaves swallow the gaps a gripper needs between
  # fruit and spurs (oracle, global-to-local, 3 episodes: 47 % of reachable fruit harvested at
  # 5 cm, 58 % at 2 cm).
  resolution: 0.02
