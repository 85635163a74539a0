# The smallest useful floor: 3 x 3 junctions, one pick-up, one drop-off, one obstacle.
# Used by the tests and for quick learning checks.
name: tiny
description: 3 x 3 test floor with one robot start, one K, one M and one obstacle
grid: {columns: 3, rows: 3, spacing: 14.0}
aisles: {lanes: 2, lane_width: 1.0, speed: 1.0}
pickups:
  K1: [[1, 2], [2, 2]]
dropoffs:
  M1: [[2, 0], [1, 0]]
obstacles:
  Z1: [[1, 1], [2, 1]]
robots:
  A: [[0, 0], [0, 1]]
  B: [[0, 2], [1, 2]]
extra_starts: {spacing: 4.0}
stations: {length: 4.0, load_time: 2.0, unload_time: 2.0}
