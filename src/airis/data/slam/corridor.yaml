# Ring corridor (airis issue 11): centre-line a 50 x 10 m rectangle (x 0..50, y 0..10),
# corridor 2.0 m wide x 2.8 m high, plain 0.2 m walls, ceiling panels every 6 m, floor mats.
# Units: m, degrees. Format and dimensions: README.md in this folder.
name: corridor
boxes:
  # floor (top at z = 0) and ceiling (underside at z = 2.8), over the whole ring
  - {center: [25, 5, -0.1], size: [52.4, 12.4, 0.2]}
  - {center: [25, 5, 2.9], size: [52.4, 12.4, 0.2]}
  # outer walls (faces 1.0 m outside the centre-line), meeting at the corners
  - {center: [25, -1.1, 1.4], size: [52.4, 0.2, 2.8]}  # south
  - {center: [25, 11.1, 1.4], size: [52.4, 0.2, 2.8]}  # north
  - {center: [-1.1, 5, 1.4], size: [0.2, 12.4, 2.8]}  # west
  - {center: [51.1, 5, 1.4], size: [0.2, 12.4, 2.8]}  # east
  # inner walls (faces 1.0 m inside the centre-line), meeting at the corners
  - {center: [25, 1.1, 1.4], size: [48, 0.2, 2.8]}  # south
  - {center: [25, 8.9, 1.4], size: [48, 0.2, 2.8]}  # north
  - {center: [1.1, 5, 1.4], size: [0.2, 8, 2.8]}  # west
  - {center: [48.9, 5, 1.4], size: [0.2, 8, 2.8]}  # east
  # ceiling panels 1.2 x 0.6 x 0.03 m, 5 cm below the ceiling, every 6 m along the
  # centre-line (s = 3, 9, ..., 117 m counter-clockwise from (0, 0)), orientation alternating
  - {center: [3, 0, 2.67], size: [1.2, 0.6, 0.06]}  # s = 3 m
  - {center: [9, 0, 2.67], size: [0.6, 1.2, 0.06]}  # s = 9 m
  - {center: [15, 0, 2.67], size: [1.2, 0.6, 0.06]}  # s = 15 m
  - {center: [21, 0, 2.67], size: [0.6, 1.2, 0.06]}  # s = 21 m
  - {center: [27, 0, 2.67], size: [1.2, 0.6, 0.06]}  # s = 27 m
  - {center: [33, 0, 2.67], size: [0.6, 1.2, 0.06]}  # s = 33 m
  - {center: [39, 0, 2.67], size: [1.2, 0.6, 0.06]}  # s = 39 m
  - {center: [45, 0, 2.67], size: [0.6, 1.2, 0.06]}  # s = 45 m
  - {center: [50, 1, 2.67], size: [1.2, 0.6, 0.06]}  # s = 51 m
  - {center: [50, 7, 2.67], size: [0.6, 1.2, 0.06]}  # s = 57 m
  - {center: [47, 10, 2.67], size: [1.2, 0.6, 0.06]}  # s = 63 m
  - {center: [41, 10, 2.67], size: [0.6, 1.2, 0.06]}  # s = 69 m
  - {center: [35, 10, 2.67], size: [1.2, 0.6, 0.06]}  # s = 75 m
  - {center: [29, 10, 2.67], size: [0.6, 1.2, 0.06]}  # s = 81 m
  - {center: [23, 10, 2.67], size: [1.2, 0.6, 0.06]}  # s = 87 m
  - {center: [17, 10, 2.67], size: [0.6, 1.2, 0.06]}  # s = 93 m
  - {center: [11, 10, 2.67], size: [1.2, 0.6, 0.06]}  # s = 99 m
  - {center: [5, 10, 2.67], size: [0.6, 1.2, 0.06]}  # s = 105 m
  - {center: [0, 9, 2.67], size: [1.2, 0.6, 0.06]}  # s = 111 m
  - {center: [0, 3, 2.67], size: [0.6, 1.2, 0.06]}  # s = 117 m
  # floor mats 1.5 x 1.0 x 0.015 m (long side along the corridor)
  - {center: [20, 0, 0.0075], size: [1.5, 1, 0.015], rpy_deg: [0, 0, 0]}  # s = 20 m
  - {center: [50, 5, 0.0075], size: [1.5, 1, 0.015], rpy_deg: [0, 0, 90]}  # s = 55 m
  - {center: [25, 10, 0.0075], size: [1.5, 1, 0.015], rpy_deg: [0, 0, 0]}  # s = 85 m
  - {center: [0, 5, 0.0075], size: [1.5, 1, 0.015], rpy_deg: [0, 0, 90]}  # s = 115 m
trajectory:
  # one lap on the centre-line from the middle of the south side, counter-clockwise
  waypoints: [[25, 0], [50, 0], [50, 10], [0, 10], [0, 0]]
  speed: 1.2
  closed: true
