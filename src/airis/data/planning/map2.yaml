# Reconstruction of the paper's Map 2 (ERRATA 06: the maps exist only as figures): a general
# scene. A large non-convex C-shaped polygon holds the start; its 140 px mouth faces the left
# border, away from the goal, so the path leaves it and goes round it (over or under, equally
# long) to the goal at the middle of the right border. Six convex polygons stand on the
# borders, where they shape the free space without splitting it into more routes.
# Calibrated on Table 3 (RRT 986 px, eps 10: 730 px, 74 %); see README.md.
name: map2
bounds: [0, 0, 600, 600]
start: [270, 270]
goal: [570, 270]
obstacles:
- [[120, 130], [350, 130], [350, 410], [120, 410], [120, 340], [140, 340], [140, 390], [330, 390],
   [330, 150], [140, 150], [140, 200], [120, 200]]
- [[0, 0], [90, 0], [60, 70], [0, 90]]
- [[400, 0], [520, 0], [470, 70]]
- [[600, 120], [600, 260], [530, 200]]
- [[0, 480], [70, 520], [40, 600], [0, 600]]
- [[250, 600], [300, 530], [370, 600]]
- [[600, 420], [600, 480], [520, 450]]
