# City block loop (airis issue 11): the walker goes once round a 70 x 40 m block on the
# sidewalk (centre-line x 0..70, y 0..40, counter-clockwise from (35, 0)) at 1.5 m/s.
# Inner facades 1.5 m inside the walking line (some set back), a 10 m road outside with
# parked cars, trees on the curb side, facades across the road 14.5 m out; 8-30 m tall.
# Units: m, degrees. See README.md.
name: street
gps:
  origin_lla: [28.13, 112.99, 50.0]
boxes:
  # ground plane (top z = 0)
  - {center: [35, 20, -0.1], size: [200, 160, 0.2]}
  # inner block, south row (facades at y = 1.5 + setback, 12 m deep)
  - {center: [8.75, 7.5, 6], size: [14.5, 12, 12]}
  - {center: [23, 8, 11], size: [14, 11, 22]}  # 1.0 m setback
  - {center: [37, 7.5, 4.5], size: [14, 12, 9]}
  - {center: [50.5, 7.75, 6], size: [13, 11.5, 12]}  # podium, 0.5 m setback
  - {center: [50.5, 9.75, 14], size: [13, 7.5, 28]}  # tower set back 4.5 m
  - {center: [62.75, 7.5, 7.5], size: [11.5, 12, 15]}
  # inner block, north row (facades at y = 38.5 - setback)
  - {center: [7.75, 32.5, 9], size: [12.5, 12, 18]}
  - {center: [20.5, 31.75, 5], size: [13, 10.5, 10]}  # 1.5 m setback
  - {center: [36, 32.5, 12.5], size: [18, 12, 25]}
  - {center: [51.5, 32.5, 4], size: [13, 12, 8]}
  - {center: [63.25, 32.25, 7], size: [10.5, 11.5, 14]}  # 0.5 m setback
  # inner block, west and east (between the rows)
  - {center: [7.5, 20, 10], size: [12, 13, 20]}
  - {center: [62.1, 20, 5.5], size: [11.2, 13, 11]}  # 0.8 m setback
  # facade details: bay windows over the sidewalk (z 4-7 m), pilasters
  - {center: [22, 2, 5.5], size: [4, 1, 3]}  # bay, south
  - {center: [35.5, 38.9, 6], size: [5, 0.8, 3]}  # bay, north
  - {center: [2, 20, 5.5], size: [1, 5, 3]}  # bay, west
  - {center: [46, 1.85, 4], size: [0.4, 0.3, 8]}  # pilaster
  - {center: [49, 1.85, 4], size: [0.4, 0.3, 8]}  # pilaster
  - {center: [52, 1.85, 4], size: [0.4, 0.3, 8]}  # pilaster
  - {center: [55, 1.85, 4], size: [0.4, 0.3, 8]}  # pilaster
  # across the road: south (y <= -14.5), north (y >= 54.5), west (x <= -14.5), east (x >= 84.5)
  - {center: [3.5, -20.5, 8], size: [17, 12, 16]}
  - {center: [21, -20.5, 4.5], size: [18, 12, 9]}
  - {center: [41, -20.5, 15], size: [22, 12, 30]}
  - {center: [63.5, -20.5, 6.5], size: [23, 12, 13]}
  - {center: [7.5, 60.5, 5.5], size: [25, 12, 11]}
  - {center: [29, 60.5, 12], size: [18, 12, 24]}
  - {center: [47, 60.5, 7], size: [18, 12, 14]}
  - {center: [65.5, 60.5, 9.5], size: [19, 12, 19]}
  - {center: [-20.5, 5, 5], size: [12, 20, 10]}
  - {center: [-20.5, 22.5, 13], size: [12, 15, 26]}
  - {center: [-20.5, 37.5, 6.5], size: [12, 15, 13]}
  - {center: [90.5, 3.5, 10.5], size: [12, 17, 21]}
  - {center: [90.5, 21.5, 4], size: [12, 19, 8]}
  - {center: [90.5, 38, 8.5], size: [12, 14, 17]}
  # parked cars 4.5 x 1.8 x 1.5 m, 2.5-4.3 m outside the walking line
  - {center: [14, -3.4, 0.75], size: [4.5, 1.8, 1.5]}  # south
  - {center: [40, -3.4, 0.75], size: [4.5, 1.8, 1.5]}  # south
  - {center: [56, -3.4, 0.75], size: [4.5, 1.8, 1.5]}  # south
  - {center: [18, 43.4, 0.75], size: [4.5, 1.8, 1.5]}  # north
  - {center: [38, 43.4, 0.75], size: [4.5, 1.8, 1.5]}  # north
  - {center: [60, 43.4, 0.75], size: [4.5, 1.8, 1.5]}  # north
  - {center: [-3.4, 10, 0.75], size: [4.5, 1.8, 1.5], rpy_deg: [0, 0, 90]}  # west
  - {center: [-3.4, 24, 0.75], size: [4.5, 1.8, 1.5], rpy_deg: [0, 0, 90]}  # west
  - {center: [73.4, 8, 0.75], size: [4.5, 1.8, 1.5], rpy_deg: [0, 0, 90]}  # east
  - {center: [73.4, 22, 0.75], size: [4.5, 1.8, 1.5], rpy_deg: [0, 0, 90]}  # east
  - {center: [73.4, 33, 0.75], size: [4.5, 1.8, 1.5], rpy_deg: [0, 0, 90]}  # east
  # box crowns (2.6 m cubes turned 45 deg, z 3.0-5.6 m) of four trees
  - {center: [22, -1, 4.3], size: [2.6, 2.6, 2.6], rpy_deg: [0, 0, 45]}
  - {center: [10, 41, 4.3], size: [2.6, 2.6, 2.6], rpy_deg: [0, 0, 45]}
  - {center: [64, 41, 4.3], size: [2.6, 2.6, 2.6], rpy_deg: [0, 0, 45]}
  - {center: [71, 14, 4.3], size: [2.6, 2.6, 2.6], rpy_deg: [0, 0, 45]}
cylinders:
  # trees 1.0 m outside the walking line: trunks r 0.15 m, 3.2 m; crowns r 1.6 m, z 3.0-6.0 m
  - {base: [8, -1, 0], radius: 0.15, height: 3.2}
  - {base: [8, -1, 3], radius: 1.6, height: 3.0}
  - {base: [22, -1, 0], radius: 0.15, height: 3.2}
  - {base: [48, -1, 0], radius: 0.15, height: 3.2}
  - {base: [48, -1, 3], radius: 1.6, height: 3.0}
  - {base: [62, -1, 0], radius: 0.15, height: 3.2}
  - {base: [62, -1, 3], radius: 1.6, height: 3.0}
  - {base: [10, 41, 0], radius: 0.15, height: 3.2}
  - {base: [30, 41, 0], radius: 0.15, height: 3.2}
  - {base: [30, 41, 3], radius: 1.6, height: 3.0}
  - {base: [50, 41, 0], radius: 0.15, height: 3.2}
  - {base: [50, 41, 3], radius: 1.6, height: 3.0}
  - {base: [64, 41, 0], radius: 0.15, height: 3.2}
  - {base: [-1, 12, 0], radius: 0.15, height: 3.2}
  - {base: [-1, 12, 3], radius: 1.6, height: 3.0}
  - {base: [-1, 28, 0], radius: 0.15, height: 3.2}
  - {base: [-1, 28, 3], radius: 1.6, height: 3.0}
  - {base: [71, 14, 0], radius: 0.15, height: 3.2}
  - {base: [71, 30, 0], radius: 0.15, height: 3.2}
  - {base: [71, 30, 3], radius: 1.6, height: 3.0}
movers:
  # 10 pedestrians, r 0.25 m, 1.75 m tall; loop: false = back and forth
  - {radius: 0.25, height: 1.75, speed: 1.2, loop: false, path: [[-5, -13], [75, -13]]}  # south, across the road
  - {radius: 0.25, height: 1.75, speed: 1.4, loop: false, path: [[70, -12.5], [0, -12.5]]}  # south, across the road
  - {radius: 0.25, height: 1.75, speed: 1.1, loop: false, path: [[0, 53], [70, 53]]}  # north, across the road
  - {radius: 0.25, height: 1.75, speed: 1.3, loop: false, path: [[65, 52.5], [5, 52.5]]}  # north, across the road
  - {radius: 0.25, height: 1.75, speed: 1, loop: false, path: [[-13, -5], [-13, 45]]}  # west, across the road
  - {radius: 0.25, height: 1.75, speed: 1.5, loop: false, path: [[83, 45], [83, -5]]}  # east, across the road
  - {radius: 0.25, height: 1.75, speed: 1.2, loop: false, path: [[30, -1.8], [30, -12.8]]}  # crossing the south road
  - {radius: 0.25, height: 1.75, speed: 1, loop: false, path: [[71.8, 20], [82.8, 20]]}  # crossing the east road
  - {radius: 0.25, height: 1.75, speed: 1.3, loop: false, path: [[10, 1], [60, 1]]}  # walker's sidewalk, building side
  - {radius: 0.25, height: 1.75, speed: 1, loop: true, path: [[1, 1], [69, 1], [69, 39], [1, 39]]}  # round the block, building side
trajectory:
  waypoints: [[35, 0], [70, 0], [70, 40], [0, 40], [0, 0]]
  speed: 1.5
  closed: true
