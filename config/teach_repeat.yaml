# Teach and repeat settings. Units: metres, degrees, seconds. Every key is optional (the value
# shown is the default); an unknown key is an error. The ICP itself (shared with `tnr prune`)
# is config/icp.yaml, the elevation mapper config/elevation.yaml: they are named here so that
# teach, repeat and prune always use the same three files.
icp: icp.yaml              # relative to this file
elevation: elevation.yaml  # relative to this file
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
repeat:
  min_inlier_ratio: 0.8    # acceptance test of each scan's ICP: a wrong minimum keeps ~0.6, a right one ~0.98
  max_residual: 0.25       # RMS of the kept pairs (within the ICP gate of icp.yaml)
  max_jump: 0.3            # from the odometry prior while tracking
  max_jump_deg: 5.7        # in heading
  max_jump_tilt_deg: 20.0  # in pitch and roll: odometry does not see them (a ramp tips the robot at once)
  lost_after_s: 0.5        # rejected this long: lost (DESIGN.md watchdog)
  reacquire_scans: 3       # accepted scans in a row to leave the lost state
  # Initial acquisition (and re-acquisition) accepts corrections inside the ellipsoid the map
  # was pruned for (seed 000 eq. 1). A pruned map records its own; these apply otherwise.
  acquire_x: 1.5
  acquire_y: 0.75
  acquire_theta_deg: 10.3
