# Denser obstacle maps at 5 cm voxels for the fine-grid planner-selection sweep
# (config/sweeps/selector_fine_dense.yaml; README "Choosing a planner from the ECS"):
# config/selector_mapgen_fine.yaml with the obstacles' total occupancy drawn in [0.25, 0.45]
# (the paper's range is [0, 0.25]), nothing else changed.
# Map generator parameters (quadplan::MapGenParams, include/quadplan/mapgen/mapgen.h).
# Load with loadYamlFile<MapGenParams>(path, ""). Ranges are [min, max], drawn uniformly.
# Heights (z) are above the box floor. Values here are the struct defaults.

box:
  origin: [-10.0, -5.0, 0.0]  # [m] lower corner of the map box
  size: [20.0, 10.0, 5.0]     # [m] box extent x, y, z (paper: 20 x 10 x 5 m)
  resolution: 0.05            # [m] voxel edge of the feasibility / occupancy grid
point_spacing: 0.05           # [m] lattice spacing of generated points (voxel centres)

maze:
  cells_x: 10                 # [-] cells along x (cell size = box x-size / cells_x = 2 m)
  cells_y: 5                  # [-] cells along y
  p: 0.1                      # [-] deletion probability of each wall kept by the spanning tree, in [0, 1]
  wall_thickness: 0.2         # [m] wall thickness (interior walls centred on cell edges), >= point_spacing
  wall_height: 0.0            # [m] wall height above the floor; 0 = full box height
  start: [-9.0, -4.0, 1.0]    # [m] fixed start
  goal: [9.0, 4.0, 1.0]       # [m] fixed goal

obstacles:
  total_occupancy: [0.25, 0.45] # [-] total occupancy target drawn per map (paper: [0, 0.25])
  random_split: true            # [-] type shares = weight * U(0, 1), normalised; false: weights
  max_rejections: 20            # [-] consecutive rejected shapes that end a type
  max_shapes: 5000              # [-] bound on shapes sampled per map
  ground_cylinders:             # vertical cylinders standing on the floor
    weight: 1.0                 # [-] relative share of the occupancy (0 disables)
    radius: [0.2, 0.6]          # [m]
    height: [1.0, 5.0]          # [m]
  floating_cylinders:           # flat-capped cylinders with a tilted axis
    weight: 1.0                 # [-]
    radius: [0.1, 0.4]          # [m]
    length: [1.0, 4.0]          # [m] axis length
    z: [0.5, 4.5]               # [m] centre height
    tilt: [0.0, 1.5707963267948966]  # [rad] axis angle from vertical (azimuth uniform)
  ellipsoids:                   # uniformly random orientation
    weight: 1.0                 # [-]
    semi_axis: [0.2, 1.2]       # [m] each semi-axis drawn independently
    z: [0.5, 4.5]               # [m] centre height
  polytopes:                    # H-polytopes: rotated tetrahedron faces + random faces
    weight: 1.0                 # [-]
    offset: [0.4, 1.2]          # [m] distance of each face plane from the centre
    extra_faces: [2, 10]        # [-] random faces beyond the bounding 4 (whole numbers)
    z: [0.5, 4.5]               # [m] centre height
  rings:                        # tori (circular gates)
    weight: 1.0                 # [-]
    radius: [0.6, 1.5]          # [m] major radius
    tube: [0.1, 0.25]           # [m] tube radius (>= 0.087 keeps the ring closed at 0.1 m)
    z: [1.0, 4.0]               # [m] centre height
    tilt: [0.0, 0.0]            # [rad] tilt of the ring plane from vertical
  gates:                        # rectangular frames
    weight: 1.0                 # [-]
    width: [1.2, 3.0]           # [m] outer width
    height: [1.2, 3.0]          # [m] outer height
    bar: [0.1, 0.3]             # [m] bar thickness in the gate plane
    depth: [0.1, 0.3]           # [m] depth along the gate normal
    z: [1.0, 4.0]               # [m] centre height
    tilt: [0.0, 0.0]            # [rad] tilt of the gate plane from vertical

real:
  cloud: ""                     # [-] cloud file to crop (read by the caller's loader); "" = preloaded
  sample_window: true           # [-] draw the window x/y corner from the seed inside the cloud extent
  window_xy: [0.0, 0.0]         # [m] window lower x, y corner in the cloud frame (if not sampled)
  ground_percentile: 0.02       # [-] quantile of z in the window footprint taken as the ground
  ground_offset: 0.0            # [m] window bottom = ground - ground_offset
  min_points: 500               # [-] reject windows with fewer points
  min_occupied_fraction: 0.002  # [-] reject windows with a smaller occupied voxel share
  max_window_attempts: 50       # [-] window samples before giving up
  downsample: true              # [-] one point (voxel centre) per point_spacing voxel

start_goal:                     # random start/goal (obstacle and real maps)
  z: [0.5, 4.5]                 # [m] height range above the floor
  xy_margin: 0.5                # [m] distance from the box sides
  min_separation_ratio: 0.7     # [-] |start - goal| >= ratio * box x-size
  min_clearance: 0.6            # [m] distance to the nearest obstacle point
  max_samples: 20000            # [-] candidate positions before giving up

feasibility:
  enabled: true                 # [-] keep only maps whose goal is reachable from the start
  robot_radius: 0.2             # [m]
  inflation_margin: 0.3         # [m] obstacle inflation beyond the robot radius
  goal_tolerance: 1.0           # [m] goal region radius
  max_attempts: 50              # [-] maps generated (derived seeds) before giving up
