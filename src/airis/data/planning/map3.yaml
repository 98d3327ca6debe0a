# Reconstruction of the paper's Map 3 (ERRATA 06: the maps exist only as figures): circular
# obstacles approximated by 50-gons. A large circle blocks the straight line from the start
# (left) to the goal (right); four circles on the diagonals and two near the top and bottom
# borders shape the ways round it, which are mirror images and equally long.
# Calibrated on Table 4 (RRT 613 px, eps 10: 505 px, 82 %); see README.md.
name: map3
bounds: [0, 0, 600, 600]
start: [60, 300]
goal: [540, 300]
obstacles:
- {circle: [300, 300], radius: 90}
- {circle: [170, 170], radius: 45}
- {circle: [430, 430], radius: 45}
- {circle: [170, 430], radius: 45}
- {circle: [430, 170], radius: 45}
- {circle: [300, 80], radius: 40}
- {circle: [300, 520], radius: 40}
