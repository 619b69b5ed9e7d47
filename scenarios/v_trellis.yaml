# A V-trellis: trees lean alternately towards and away from the robot by 15 degrees.
name: v_trellis
seed: 5
orchard:
  architecture: v_trellis
  trees: 4
  spacing_m: 0.9
  canopy_depth_m: 0.6
  tree:
    height_m: [3.0, 3.3]
    lateral_length_m: [0.3, 0.5]
  trellis:
    v_angle_deg: 15
  fruit:
    per_tree: 35
robot:
  row_distance_m: 0.8
planner:
  # Bounded by iterations, with the clock as a backstop only: the same seed gives the same harvest
  # whatever the machine's load (a 1 s wall-clock limit alone moved a 10-episode count by up to 14).
  max_iterations: 20000
  time_limit_s: 30
map:
  # As in paper_fankhauser: 2 cm leaves leave the gripper its gaps between fruit, spurs and wires.
  resolution: 0.02
