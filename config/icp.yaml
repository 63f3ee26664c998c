# The ICP localiser (issue 6): one file for teach odometry, repeat localisation and the offline
# pruner (LOCALISES), so the pruner judges nodes with exactly the robot's ICP. Units: metres,
# radians. Every key is optional (the value shown is the default); an unknown key is an error.
preset: custom          # custom | seed000 (seed 000's libpointmatcher chain: 15 % / 25 % random
                        # sub-sampling, trimmed 0.90, normal angle 0.79 rad, 40 iterations);
                        # with seed000 the defaults below are the preset's, keys given override it
input:
  voxel: 0.25           # voxel-grid downsampling of both clouds before ICP (0: off)
registration:
  metric: gicp            # gicp (plane-regularised GICP, small_gicp style) | point_to_plane | point_to_point
  class_aware: false      # seed 002 eq. (4): pairs by point class (needs classified clouds): ground to
                          # ground, vertical/gap/edge to their own or unknown/above, unknown/above to any
  max_iterations: 40
  translation_epsilon: 0.001   # converged when an update moves less than this ...
  rotation_epsilon: 0.001      # ... and turns less than this
  lm_lambda: 0.0               # Levenberg-Marquardt damping (0: Gauss-Newton)
  coarse_stride: 8             # while updates are large, iterate on every 8th point (1: off) ...
  coarse_min_points: 2000      # ... when at least this many are sampled ...
  coarse_switch: 0.01          # ... until an update moves less than this ...
  coarse_switch_angle: 0.002   # ... and turns less than this; convergence is judged on all points
sampling:
  reading_fraction: 1.0    # random share of the source (reading) points used per registration
  reference_fraction: 1.0  # random share of the target (reference) points kept
  seed: 1
rejection:
  max_correspondence_distance: 1.0  # pairs farther apart are dropped
  trim_ratio: 1.0          # keep this share of the closest pairs (1: all)
  max_normal_angle: 3.2    # drop pairs whose normals differ more (>= pi: off)
  kernel: none             # none | huber | cauchy | tukey
  kernel_scale: 0.2        # the kernel's scale on the residual
  min_points: 20           # fewer source or target points: too_few_points
  min_correspondences: 12  # fewer pairs kept: too_few_correspondences
normals:                   # the neighbourhood of a point: its normal and GICP covariance
  method: knn              # knn: `neighbours` nearest (GICP: best here) | radius: every point within `radius`, checked below
  neighbours: 10           # knn: k nearest points
  radius: 1.0              # radius: neighbours within this (knn: the search is also bounded by it)
  min_points: 6            # radius: fewer neighbours: no normal
  min_spread: 0.05         # radius: middle / largest eigenvalue at least this (one lidar ring is a line);
                           # knn: the same test for a normal from fewer than k within the radius
  max_flatness: 0.3        # radius: smallest / middle eigenvalue at most this for a normal
mahalanobis:
  enabled: false           # weight pairs by their residual covariance (seed 002 eq. 3)
  point_noise: 0.03        # isotropic per-point sensor noise (1 sigma) added to the height variance
limits:
  max_translation_change: 10.0  # a result farther than this from the start: diverged
  max_rotation_change: 1.6
  degeneracy_ratio_min: 1.0e-6  # smallest/largest eigenvalue below this: degenerate
capacity:
  max_source_points: 140000
  max_target_points: 140000
localises:                 # seed 000, Section III-A
  x: 1.5                   # semi-axes of the disturbance ellipsoid, eq. (1)
  y: 0.75
  theta: 0.18
  eps_pos: 0.2             # eq. (8)
  eps_angle: 0.09
  # Not the seed's: a sample whose ICP keeps fewer pairs than this fails as well (0: eq. 8
  # alone). Repeat refuses an ICP under 0.8 (teach_repeat.yaml repeat.min_inlier_ratio), and a
  # repeat pass 0.5 m off the path keeps 0.02-0.05 fewer pairs than the teach scans LOCALISES
  # tests at the same distance from the node (docs/prune.md): without it, open ground keeps
  # references 10-18 m apart that repeat then refuses.
  min_inlier_ratio: 0.85
  samples: 25              # P
  threads: 1               # > 1: the P ICPs in parallel
  seed: 1
  stop_at_first_failure: false
