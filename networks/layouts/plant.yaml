# A plant floor that is not a grid: aisles of different lengths, a diagonal (C0-M1), a
# one-way loop round the outside (top aisle eastbound, bottom aisle westbound), a two-lane
# middle aisle and a dead-end bay (C2-BAY) with a pick-up station in it. Its network is
# made with netconvert from the plain XML in plant/ (python -m networks.plain
# networks/layouts/plant/plant) and can be edited in netedit: make net-edit LAYOUT=plant.
name: plant
description: 110 x 85 m plant with one-way aisles, a diagonal and a dead-end bay
network: plant/plant.net.xml
pickups:
  K1: C2BAY          # in the dead-end bay: robots turn round at its end
  K2: E0C0           # on the one-way bottom aisle
dropoffs:
  M1: C0M1           # on the diagonal
  M2: E2E1
  M3: W1C1           # on the two-lane middle aisle
obstacles:
  Z1: M1T            # blocks M1-T both ways
robots:
  A: W2W1
  B: E1E2
  C: C0C1
  D: TE2
extra_starts: {spacing: 4.0}
stations: {length: 8.0, load_time: 10.0, unload_time: 10.0}
zones:
  bay: {edges: [C2BAY, BAYC2], speed: 0.5}
