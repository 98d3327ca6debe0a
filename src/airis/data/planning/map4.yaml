# Reconstruction of the paper's Map 4 (ERRATA 06: the maps exist only as figures): a narrow
# passage with few entrances. A wall from the bottom border divides the map; its only passage
# is 50 px wide at the top. Start and goal are at the bottom on either side, so the path climbs
# to the passage and back down; shelves standing on the side borders narrow the two halves.
# Calibrated on Table 5 (RRT 1536 px, eps 10: 1190 px, 77 %); see README.md.
name: map4
bounds: [0, 0, 600, 600]
start: [50, 50]
goal: [550, 50]
obstacles:
- [[285, 0], [315, 0], [315, 550], [285, 550]]   # dividing wall, passage y = 550 .. 600
- [[0, 200], [150, 200], [150, 230], [0, 230]]
- [[450, 200], [600, 200], [600, 230], [450, 230]]
- [[0, 400], [120, 400], [120, 430], [0, 430]]
- [[480, 400], [600, 400], [600, 430], [480, 430]]
