# A planar fruiting wall on a four-wire trellis: robot-friendly, fruit close to one plane.
name: trellis
seed: 11
orchard:
  architecture: planar_wall
  trees: 4
  spacing_m: 0.9
  canopy_depth_m: 0.5
  tree:
    height_m: [3.0, 3.2]
    laterals_min: 12
    laterals_max: 16
    lateral_length_m: [0.35, 0.6]
  fruit:
    per_tree: 35
robot:
  row_distance_m: 0.6
  arm_height_m: 1.2
planner:
  # Bounded by iterations, with the clock as a backstop only: the same seed gives the same harvest
  # whatever the machine's load (a 1 s wall-clock limit alone moved a 10-episode count by up to 14).
  max_iterations: 20000
  time_limit_s: 30
map:
  # As in paper_fankhauser: 2 cm leaves leave the gripper its gaps between fruit, spurs and wires.
  resolution: 0.02
