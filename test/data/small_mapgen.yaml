# Small maps for tests that run the real quadplan_cli (test/python): a 6 x 4 x 3 m box at
# 0.2 m, a 3 x 2-cell maze and a few obstacles; generate + plan + fly take well under a second.
box:
  origin: [0.0, 0.0, 0.0]
  size: [6.0, 4.0, 3.0]
  resolution: 0.2
point_spacing: 0.2
maze:
  cells_x: 3
  cells_y: 2
  p: 0.1
  wall_thickness: 0.2
  start: [1.0, 1.0, 1.5]
  goal: [5.0, 3.0, 1.5]
obstacles:
  total_occupancy: [0.0, 0.06]
  ground_cylinders: {radius: [0.2, 0.4], height: [1.0, 3.0]}
  floating_cylinders: {radius: [0.1, 0.3], length: [0.5, 1.5], z: [0.8, 2.2]}
  ellipsoids: {semi_axis: [0.2, 0.5], z: [0.8, 2.2]}
  polytopes: {offset: [0.3, 0.5], z: [0.8, 2.2]}
  rings: {radius: [0.5, 0.8], tube: [0.1, 0.15], z: [1.0, 2.0]}
  gates: {width: [1.0, 1.6], height: [1.0, 1.6], z: [1.0, 2.0]}
start_goal:
  z: [1.0, 2.0]
  xy_margin: 0.6
  min_separation_ratio: 0.6
  min_clearance: 0.6
