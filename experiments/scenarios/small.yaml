# A quick room for tests and smoke runs: 4 x 3 m, one box, a door, no people.
name: small
size: [4.0, 3.0]
furniture:
  - {name: box, center: [2.0, 1.5], size: [0.6, 0.4], angle: 0.0}
doors:
  - {wall: east, at: 1.5, width: 0.8, schedule: [[5, 15]]}
litter: {count: 60, distribution: near_walls, near_wall_fraction: 0.7, band: 0.3}
robots:
  flo: {pose: [0.25, 1.0, 1.5708]}   # heading north, 0.25 m from the west wall, on its left
  joh: {pose: [2.0, 2.4, 3.1416]}
