# The paper's electronic map (Figures 13-14): 11 x 11 aisle junctions, 28 m apart,
# two pick-up stations K, two drop-off stations M, five obstacles Z, robots A-D.
name: paper
description: Reference factory floor of the paper (11 x 11 nodes, 28 m, 5 obstacles)
grid:
  columns: 11
  rows: 11
  spacing: 28.0          # m between neighbouring junctions
aisles:
  lanes: 2               # lanes per direction
  lane_width: 1.0        # m
  speed: 1.0             # m/s
pickups:                 # K: station beside the right lane, travelling first node -> second
  K1: [[4, 8], [5, 8]]
  K2: [[2, 4], [2, 5]]
dropoffs:                # M
  M1: [[8, 5], [8, 4]]
  M2: [[6, 1], [7, 1]]
obstacles:               # Z: each blocks its whole aisle, every lane, both directions
  Z1: [[3, 6], [4, 6]]
  Z2: [[5, 5], [5, 6]]
  Z3: [[6, 7], [7, 7]]
  Z4: [[7, 3], [7, 4]]
  Z5: [[4, 2], [5, 2]]
robots:                  # named start places, mid-aisle, heading first node -> second
  A: [[0, 10], [1, 10]]
  B: [[10, 10], [10, 9]]
  C: [[0, 0], [0, 1]]
  D: [[10, 0], [9, 0]]
extra_starts:            # more start places on every free aisle, for fleets beyond A-D
  spacing: 4.0           # m between start places along a lane
stations:
  length: 8.0            # m of lane a station serves (robots queue inside it)
  load_time: 10.0        # s dwell at K
  unload_time: 10.0      # s dwell at M
