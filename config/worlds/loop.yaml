# A closed route (~82 m) around a building block, with distinctive structures around it, for
# loop closing: the last waypoint is the first.
name: loop
kind: loop
keep_clear: 1.2
ground: {type: flat, height: 0.0, reflectivity: 0.3}
loop:
  block_half_x: {min: 9.0, max: 11.0}
  block_half_y: {min: 3.0, max: 4.0}
  block_height: {min: 4.0, max: 8.0}
  extent_x: 26.0
  extent_y: 16.0
  walls: {min: 6, max: 10}
  wall_length: {min: 2.0, max: 8.0}
  posts: {min: 15, max: 25}
  boxes: {min: 8, max: 14}
route:
  - {x: -14.0, y: -7.0}
  - {x: 0.0, y: -7.5}
  - {x: 14.0, y: -7.0}
  - {x: 15.5, y: -5.5}
  - {x: 15.5, y: 5.5}
  - {x: 14.0, y: 7.0}
  - {x: 0.0, y: 7.5}
  - {x: -14.0, y: 7.0}
  - {x: -15.5, y: 5.5}
  - {x: -15.5, y: -5.5}
  - {x: -14.0, y: -7.0}
