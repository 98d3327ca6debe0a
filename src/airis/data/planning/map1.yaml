# Reconstruction of the paper's Map 1 (ERRATA 06: the maps exist only as figures): low
# probability of a solution for RRT and a long detour. The start is shut in a 260 x 420 px
# box standing on the bottom border whose only exit is a 30 px opening low in its left wall,
# facing away from the goal; the path leaves through it, climbs the 155 px wide left corridor,
# crosses above the box and descends the right corridor to the goal at the bottom right.
# Calibrated on Table 2 (RRT 1944 px, eps 10: 1224 px, 62 %); see README.md.
name: map1
bounds: [0, 0, 600, 600]
start: [300, 220]
goal: [560, 60]
obstacles:
- [[170, 405], [430, 405], [430, 420], [170, 420]]   # top wall
- [[415, 0], [430, 0], [430, 405], [415, 405]]       # right wall, down to the border
- [[170, 0], [185, 0], [185, 105], [170, 105]]       # left wall below the 30 px opening
- [[170, 135], [185, 135], [185, 405], [170, 405]]   # left wall above the opening
