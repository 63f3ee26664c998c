# Seed 000's terasse: an open paved area with a building facade, a few walls, benches,
# planters and lamp posts, and people walking across it.
name: terrace
kind: terrace
keep_clear: 1.2
ground: {type: flat, height: 0.0, reflectivity: 0.25}
terrace:
  size_x: 40.0
  size_y: 30.0
  facade_height: {min: 6.0, max: 12.0}
  walls: {min: 3, max: 5}
  wall_length: {min: 3.0, max: 10.0}
  wall_height: {min: 0.8, max: 2.5}
  benches: {min: 6, max: 12}
  planters: {min: 6, max: 12}
  posts: {min: 6, max: 12}
people:
  count: {min: 3, max: 6}
  speed: {min: 1.0, max: 1.4}
  path_length: {min: 8.0, max: 25.0}
  loop_probability: 0.4
  reflectivity: 0.4
  region: {x0: -17.0, y0: -12.0, x1: 17.0, y1: 12.0}
route:
  - {x: -14.0, y: -8.0}
  - {x: -4.0, y: -9.5}
  - {x: 8.0, y: -8.0}
  - {x: 14.0, y: -3.0}
  - {x: 13.0, y: 5.0}
  - {x: 5.0, y: 9.0}
  - {x: -6.0, y: 8.0}
  - {x: -13.0, y: 3.0}
  - {x: -12.0, y: -5.0}
