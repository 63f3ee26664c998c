# Clearpath Husky A300: four Lynx motor controllers on CAN (docs/protocols.md 2.3-2.4).
# Units: metres, seconds, radians. Every key is optional (the value shown is the default).
protocol: lynx
bus: can://vcan0               # the A300 bridges the MCU's motor bus to vcan0
# The HDL-32E on the base: x, y, z (m), roll, pitch, yaw (rad) of the lidar in the base frame
# (base frame: on the ground under the centre of the wheels, x forward, z up).
lidar_extrinsic: [0.05, 0.0, 0.62, 0.0, 0.0, 0.0]
geometry:
  wheel_radius: 0.1625         # control.yaml (the URDF says 0.1651)
  track: 0.562                 # URDF, control.yaml and the user manual agree
  track_multiplier: 1.75       # skid steer turns as if the track were this much wider
limits:
  max_v: 2.0                   # m/s
  max_a: 2.0                   # m/s^2 (Clearpath: 2.0-4.0)
  max_w: 2.0                   # rad/s
  max_alpha: 4.0               # rad/s^2
nodes: [101, 102, 103, 104]    # RL FL FR RR
directions: [1, 1, -1, -1]     # wheel forward = controller value x direction
control:
  demand_hz: 50
  command_timeout: 0.25        # s without an upstream command: zero demands
  feedback_timeout: 0.1        # s without feedback from a node: fault, stop
  protection_period: 1.0       # s between system protection messages
odometry:
  source: travel               # travel (encoder position) | velocity
  noise_per_metre: 0.01        # variance of a side's travel per metre rolled (m^2/m)
