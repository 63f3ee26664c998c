# Seed 002's campus (Section 6.1, Tables 1-3): two nested loops that return to their start, an
# inner one of 188 m and an outer one of 284 m, on uneven outdoor ground between buildings,
# with trees, kerbs along the paths, lamp posts, benches and hedges; the wheels slip as
# outdoors. Both loops start at (0, 1.5) heading north and share their first 93 m.
#   tnr sim --world campus --route inner|outer --pass teach --out DIR
name: campus
kind: campus
keep_clear: 1.2
ground: {type: hills, height: 0.0, reflectivity: 0.25, amplitude: {min: 0.2, max: 0.4}, wavelength: {min: 50.0, max: 90.0}, waves: 3}
motion: {slip: 0.02, heading_noise: 0.01}
campus:
  x0: -25.0
  x1: 105.0
  y0: -48.0
  y1: 58.0
  buildings:
    - {x0: 5.0, x1: 27.0, y0: 5.0, y1: 30.75, height: {min: 8.0, max: 16.0}}    # inside the inner loop
    - {x0: 31.0, x1: 55.0, y0: 5.0, y1: 30.75, height: {min: 8.0, max: 16.0}}
    - {x0: 6.0, x1: 28.0, y0: -23.0, y1: -5.0, height: {min: 6.0, max: 12.0}}   # between the two loops
    - {x0: 33.0, x1: 54.0, y0: -23.0, y1: -5.0, height: {min: 6.0, max: 12.0}}
    - {x0: 65.0, x1: 75.0, y0: -22.0, y1: 29.0, height: {min: 10.0, max: 20.0}}
    - {x0: -5.0, x1: 35.0, y0: 41.0, y1: 55.0, height: {min: 10.0, max: 18.0}}   # outside both
    - {x0: 42.0, x1: 85.0, y0: 41.0, y1: 52.0, height: {min: 6.0, max: 14.0}}
    - {x0: -22.0, x1: -5.0, y0: -20.0, y1: 10.0, height: {min: 8.0, max: 12.0}}
    - {x0: -20.0, x1: -5.0, y0: 16.0, y1: 38.0, height: {min: 5.0, max: 9.0}}
    - {x0: 10.0, x1: 70.0, y0: -45.0, y1: -34.0, height: {min: 8.0, max: 14.0}}
    - {x0: 86.0, x1: 100.0, y0: -25.0, y1: 30.0, height: {min: 12.0, max: 24.0}}
  trees: {min: 120, max: 160}
  trunk_radius: {min: 0.12, max: 0.4}
  crown_radius: {min: 1.5, max: 3.5}
  crown_bottom: {min: 2.2, max: 4.0}
  lamp_posts: {min: 30, max: 45}
  benches: {min: 18, max: 28}
  hedges: {min: 15, max: 25}
  hedge_length: {min: 3.0, max: 10.0}
  kerb_offset: 1.6
  kerb_height: {min: 0.10, max: 0.15}
  kerb_piece: {min: 3.0, max: 8.0}
  kerb_gap: {min: 0.5, max: 4.0}
routes:
  - name: inner   # 188 m: round the two buildings in the middle
    waypoints:
      - {x: 0.0, y: 1.5}
      - {x: 0.0, y: 34.25}
      - {x: 1.5, y: 35.75}
      - {x: 58.5, y: 35.75}
      - {x: 60.0, y: 34.25}
      - {x: 60.0, y: 1.5}
      - {x: 58.5, y: 0.0}
      - {x: 1.5, y: 0.0}
      - {x: 0.0, y: 1.5}
  - name: outer   # 284 m: round the inner loop's buildings, those south of it and the east block
    waypoints:
      - {x: 0.0, y: 1.5}
      - {x: 0.0, y: 34.25}
      - {x: 1.5, y: 35.75}
      - {x: 78.5, y: 35.75}
      - {x: 80.0, y: 34.25}
      - {x: 80.0, y: -26.5}
      - {x: 78.5, y: -28.0}
      - {x: 1.5, y: -28.0}
      - {x: 0.0, y: -26.5}
      - {x: 0.0, y: 1.5}
