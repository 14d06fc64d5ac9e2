# The dump hand-off (ABBA paper, seed 001, section 2): Flo sweeps and dumps, Joh watches and vacuums.
# A 5 x 4 m room with one desk and a book on the floor (litter-coloured: the interest
# operator takes it for litter, the bump sensor tells). Flo sweeps the walls and every
# 40 s dumps what it carries on open floor, announcing it by radio; Joh, in the middle,
# keeps Flo in view and, when a dump is announced while it sees Flo, works out where the
# pile is, goes there, finds it, servos onto it and vacuums it.
name: handoff
size: [5.0, 4.0]
furniture:
  - {name: desk, center: [3.8, 3.45], size: [1.2, 0.6], angle: 0.0}
  - {name: book, center: [1.6, 1.2], size: [0.22, 0.16], angle: 0.4}
litter:
  count: 150
  distribution: near_walls
  near_wall_fraction: 0.8
  band: 0.3
robots:
  # heading north, the west wall on its left; Flo leaves its loads clear of walls and
  # furniture (a pile against a wall is swept up again on the next pass, one against the
  # desk or the book lies where Joh's vacuum cannot work) and announces only loads it had
  flo: {pose: [0.25, 1.5, 1.5708], config: {dump_clear: true, announce_empty: false}}
  joh: {pose: [2.5, 2.0, 3.1416], active: true}   # in the middle, facing Flo
radio: {latency_s: 0.05, loss: 0.0}
piles: {min_particles: 5, link_distance: 0.05, clearance: 0.3}
