# Seed 000's hallway: a straight indoor corridor, door bays on both walls, some doors open
# into rooms. Ranges ({min, max}) are drawn from the world seed.
name: hallway
kind: hallway
keep_clear: 0.8
ground: {type: flat, height: 0.0, reflectivity: 0.35}
hallway:
  length: 25.0
  width: 2.2
  height: 2.7
  wall_reflectivity: {min: 0.45, max: 0.7}
  door_reflectivity: {min: 0.2, max: 0.5}
  bay_width: {min: 3.0, max: 4.2}
  bay_gap: {min: 0.6, max: 3.0}
  door_width: {min: 0.85, max: 1.0}
  door_height: {min: 2.0, max: 2.15}
  recess_depth: {min: 0.08, max: 0.2}
  room_depth: {min: 3.0, max: 5.0}
  open_probability: 0.4
  features_per_wall: {min: 2, max: 5}
  feature_depth: {min: 0.05, max: 0.2}
route:
  - {x: 1.5, y: 0.0}
  - {x: 12.5, y: 0.0}
  - {x: 23.5, y: 0.0}
