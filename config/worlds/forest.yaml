# Seed 000's forest: dense trees of varied trunk and canopy sizes, undergrowth and logs on
# gently rolling ground; a narrow winding path (keep_clear each side: ~1.8 m clear).
name: forest
kind: forest
keep_clear: 0.9
ground: {type: hills, height: 0.0, reflectivity: 0.2, amplitude: {min: 0.3, max: 0.6}, wavelength: {min: 15.0, max: 30.0}, waves: 3}
forest:
  x0: -10.0
  x1: 70.0
  y0: -25.0
  y1: 25.0
  trees: {min: 550, max: 650}
  trunk_radius: {min: 0.1, max: 0.5}
  trunk_spacing: 0.8
  canopy_bottom: {min: 1.6, max: 4.0}
  canopy_radius: {min: 0.8, max: 2.2}
  canopies_per_tree: {min: 1, max: 3}
  bushes: {min: 400, max: 500}
  bush_radius: {min: 0.2, max: 0.6}
  logs: {min: 20, max: 40}
  log_length: {min: 1.0, max: 4.0}
route:
  - {x: 0.0, y: 0.0}
  - {x: 8.0, y: 2.5}
  - {x: 15.0, y: 6.0}
  - {x: 22.0, y: 5.0}
  - {x: 28.0, y: 0.0}
  - {x: 34.0, y: -5.0}
  - {x: 41.0, y: -6.0}
  - {x: 48.0, y: -2.0}
  - {x: 54.0, y: 4.0}
  - {x: 60.0, y: 5.0}
