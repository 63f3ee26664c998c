# Teach and repeat settings. Units: metres, degrees, seconds. Every key is optional (the value
# shown is the default); an unknown key is an error. The ICP itself (shared with `tnr prune`)
# is config/icp.yaml, the elevation mapper config/elevation.yaml: they are named here so that
# teach, repeat and prune always use the same three files.
icp: icp.yaml              # relative to this file
elevation: elevation.yaml  # relative to this file
envelope_model: envelope_model.json  # relative to this file: `tnr envelope predict`'s default model
local_map:                 # how a scan becomes the classified cloud ICP matches (and a node keeps)
  classify: true           # tag points with the elevation map's classes (class-aware ICP, seed 002 eq. 4)
  max_range: 60.0          # points farther are dropped
  max_points: 40000        # most points a local map keeps after the voxel grid (icp.yaml voxel)
teach:
  node_spacing: 0.2        # a new node every 0.2 m ... (seed 000 taught densely, then pruned)
  node_angle_deg: 5.0      # ... or 5 deg of turn
  icp_odometry: true       # scan-to-node ICP with the odometry as prior; false: odometry alone
  max_prior_jump: 0.5      # an ICP result farther than this from the odometry prior is refused
  max_prior_jump_deg: 11.5
  min_inlier_ratio: 0.3
  odometry_buffer: 4096    # odometry samples held for de-skewing (ring)
  gravity:                 # the tilt held to the HDL-32E's accelerometers (roll and pitch drift otherwise)
    gain: 0.05             # share of the tilt error corrected per scan (0: off); node 0 is levelled at once
    max_force_error: 0.03  # only scans whose specific force is within 3 % of g ...
    max_turn_rate_deg_s: 5.73  # ... while the base turns slower than this ...
    max_speed_change: 0.15     # ... and changes speed slower than this (m/s^2): gravity alone
repeat:
  min_inlier_ratio: 0.8    # acceptance test of each scan's ICP: a wrong minimum keeps ~0.6, a right one ~0.98
  max_residual: 0.25       # RMS of the kept pairs (within the ICP gate of icp.yaml)
  max_jump: 0.3            # from the odometry prior while tracking
  max_jump_deg: 5.7        # in heading
  max_jump_tilt_deg: 20.0  # in pitch and roll: odometry does not see them (a ramp tips the robot at once)
  lost_after_s: 0.5        # rejected this long: lost (docs/DESIGN.md watchdog)
  reacquire_scans: 3       # accepted scans in a row to leave the lost state
  # Initial acquisition (and re-acquisition) accepts corrections inside the ellipsoid the map
  # was pruned for (seed 000 eq. 1). A pruned map records its own; these apply otherwise.
  acquire_x: 1.5
  acquire_y: 0.75
  acquire_theta_deg: 10.3
drive:                     # `tnr repeat --drive`: the robot drives the taught route (docs/closed_loop.md)
  control_hz: 50           # tracker + safety + demands
  acquire_timeout_s: 15    # never localised this long after the start: the run ends, the robot unmoved
  give_up_after_s: 60      # one stop lasting this long ends the run (not completed)
  tracker:                 # docs/path_tracker.md
    max_speed: 1.0         # m/s; --max-speed caps it further; the taught speed profile below it
    min_speed: 0.2         # the taught profile is never followed slower
    max_lateral_accel: 0.6 # m/s^2 on bends: v <= sqrt(a / curvature)
    decel: 0.5             # m/s^2 towards the route's end
    end_tolerance: 0.15    # m: the route is completed this close to its end
    gain_lateral: 4.0      # k_y, 1/m^2: w = v (kappa - k_y e_y - k_theta sin e_theta); 0.5 m settles in 2.5 m
    gain_heading: 4.0      # k_theta, 1/m: 2 sqrt(k_y) is critically damped
    direction_window: 0.6  # m: the path's heading and curvature from +- this
  safety:                  # each rule stops the robot at once; resume only by rule
    lidar_silent_s: 0.2    # no lidar packet this long
    resume_after_s: 1.0    # every cause gone this long: drive on
    off_path: 0.0          # m from the taught path; 0: the map's envelope corridors, else its prune y semi-axis (0.75 m)
    obstacle_margin: 0.5   # m beyond the braking distance, from the front bumper
    corridor_half_width: 0.34  # m: half the Husky's 0.67 m (its swept body), plus 5 mm
    obstacle_min_points: 8 # fewer points in the corridor: the range-noise tail of a surface beside it
    front: 0.5             # m: base origin to the front bumper
    obstacle_horizon: 4.0  # m ahead of the bumper searched
    reaction_s: 0.15       # s at the current speed: scan age + a control period
    obstacle_min_height: 0.15  # m above the point's local ground (up to the robot's height)
    ground_radius: 0.3     # m: a point's ground is the scan's lowest return this near it ...
    max_ground_slope_deg: 15.0  # ... never higher above the robot's plane than this slope rises
envelope:                  # seed 001 (docs/envelope.md): predicted corridors, and repeat inside them
  level: 0.9               # a corridor's edge: where P(the scan localises) falls below this
  max_offset: 1.0          # m: predicted from -this to +this ...
  offset_step: 0.05        # m: ... in these steps (`tnr envelope predict --offsets` overrides)
  tracker_margin: 0.1      # m: `--drive --offset` is kept this far inside each node's corridor
  min_corridor: 0.25       # m: the off-path stop is never nearer the path than this (the tracker's own error)
