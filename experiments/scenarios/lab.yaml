# The lab of the ABBA papers: a 10 x 8 m room with desks, a cabinet, a table, a thin
# column, one scheduled door and two people walking loops. Litter: about 60 % of it
# within 0.3 m of the walls (where Flo sweeps), the rest across the floor.
name: lab
size: [10.0, 8.0]
furniture:
  - {name: desk-west, center: [2.5, 6.5], size: [1.6, 0.8], angle: 0.0}
  - {name: desk-east, center: [6.0, 6.6], size: [1.6, 0.8], angle: 0.0}
  - {name: cabinet, center: [9.7, 3.0], size: [0.6, 1.2], angle: 0.0}   # flush with the east wall
  - {name: table, center: [4.0, 3.0], size: [1.2, 1.2], angle: 0.3}
  - {name: column, center: [7.0, 2.0], size: [0.1, 0.1], angle: 0.0}
doors:
  - {wall: north, at: 8.0, width: 0.9, schedule: [[30, 90], [200, 260], [400, 480]]}
people:
  - {waypoints: [[1.5, 1.5], [8.0, 1.5], [8.0, 4.5], [1.5, 4.5]], speed: 0.8, radius: 0.25, patience: 8.0}
  - {waypoints: [[1.0, 5.4], [8.0, 5.4], [8.0, 7.4], [8.0, 5.4]], speed: 0.6, radius: 0.25, patience: 8.0}
litter:
  count: 400
  distribution: near_walls
  near_wall_fraction: 0.6
  band: 0.3
robots:
  flo: {pose: [0.25, 2.0, 1.5708]}   # heading north, 0.25 m from the west wall, on its left
  joh: {pose: [6.0, 3.2, 0.0]}       # parked in open floor, inside the first person's loop
piles: {min_particles: 5, link_distance: 0.05, clearance: 0.3}
