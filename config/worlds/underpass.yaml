# Seed 002's Figures 1-2 and 12-13: the path passes under a bridge, then climbs a ramp.
name: underpass
kind: underpass
keep_clear: 1.0
ground:
  type: ramp
  height: 0.0
  reflectivity: 0.3
  origin_x: 0.0
  origin_y: 0.0
  heading_deg: 0.0
  start: 25.0
  slope_deg: {min: 8.0, max: 10.0}
  length: 15.0
underpass:
  x_from: -10.0
  x_to: 50.0
  bridge:
    x: {min: 9.0, max: 12.0}
    deck_width: {min: 6.0, max: 8.0}
    deck_bottom: {min: 4.0, max: 4.5}
    deck_thickness: {min: 0.6, max: 0.9}
    span: {min: 24.0, max: 30.0}
    pillar_radius: {min: 0.3, max: 0.5}
    pillar_offset: {min: 2.5, max: 3.0}
    pillars_per_side: {min: 2, max: 3}
  wall_offset: {min: 4.0, max: 5.0}
  wall_height: {min: 1.0, max: 2.5}
  wall_segment: {min: 6.0, max: 15.0}
  wall_gap: {min: 0.0, max: 2.0}
  posts: {min: 8, max: 14}
  boxes: {min: 3, max: 6}
route:
  - {x: -5.0, y: 0.0}
  - {x: 10.0, y: 0.0}
  - {x: 25.0, y: 0.0}
  - {x: 40.0, y: 0.0}
  - {x: 46.0, y: 0.0}
