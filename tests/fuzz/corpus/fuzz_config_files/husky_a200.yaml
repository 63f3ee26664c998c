# Clearpath Husky A200, internal motor bus: TI/Puma controllers (docs/protocols.md 2.2, 2.4).
# The A200 normally talks to its host over serial (Horizon); this file serves a host wired to
# the internal CAN bus. ASSUMED (not in the sources found): device ids 2..5 in RL FL FR RR order.
protocol: puma
bus: can://can0
# The HDL-32E on the base: x, y, z (m), roll, pitch, yaw (rad) of the lidar in the base frame
# (base frame: on the ground under the centre of the wheels, x forward, z up).
lidar_extrinsic: [0.05, 0.0, 0.62, 0.0, 0.0, 0.0]
geometry:
  wheel_radius: 0.1651         # URDF and control.yaml agree
  track: 0.555                 # control.yaml (the URDF says 0.5708)
  track_multiplier: 1.875
limits:
  max_v: 1.0
  max_a: 3.0
  max_w: 2.0
  max_alpha: 6.0
nodes: [2, 3, 4, 5]
directions: [1, 1, -1, -1]
puma:
  gear_ratio: 79               # MMP GP52-079 motors
  encoder_lines: 1024          # US Digital E2-1024
control:
  demand_hz: 50
  command_timeout: 0.25
  feedback_timeout: 0.1
  protection_period: 1.0
odometry:
  source: travel
  noise_per_metre: 0.01
