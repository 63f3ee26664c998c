# The extended elevation mapper (seed 002, Section 3 and the classes of Section 4; see
# docs/elevation.md). Units: metres, m^2, degrees. Every key is optional (the value shown is the
# default); an unknown key is an error.
grid:
  resolution: 0.10           # cell side (seed 002: 10 x 10 cm)
  size: 40.0                 # side of the square grid centred on the robot (400 x 400 cells)
  max_touched_cells: 200000  # cells one scan may update before classify() (more: a full pass)
sensor_model:                # seed 002 Fig. 3: height variance = variance_base + variance_per_m * range
  variance_base: 0.0004      # m^2 (2 cm sigma at the sensor)
  variance_per_m: 0.0001     # m^2 per metre of range
  min_range: 1.0             # returns nearer than this are the robot itself: ignored
  max_range: 100.0
classes:
  vertical_variance: 0.01    # m^2: height spread over this = not observed from above (vertical)
  interval_join: 0.10        # intervals closer than this are one (seed 002: 10 cm)
  robot_height: 0.8          # an interval gap taller than this is passable below (gap)
  traversable_normal_deg: 83.0  # fitted-plane normal elevation above this = traversable (seed 002)
  edge_height: 0.20          # more than this above the neighbouring points = edge (seed 002)
  plane_fit_radius_cells: 1  # plane fitted over (2r+1)^2 cells
  min_points_per_cell: 2     # fewer returns: unknown
  max_intervals: 4           # per cell; when full the two closest are merged
features:
  per_class: 1000            # ICP points per class, chosen at random (seed 002: about 1,000)
  seed: 1                    # the random subset is the same for the same seed
