# Path E - "stadium" slot: two 0.20 m lines joined by half circles (radius 0.05 m),
# tangent-continuous, so the tool runs the whole loop at constant speed.
name: E
description: stadium slot 0.20 m x 0.10 m at 0.12 m height, tangent-continuous
start: {position: [0.0, 0.0, 0.12], orientation: [1, 0, 0, 0]}
segments:
  - line: {to: [0.20, 0.0, 0.12]}
  - arc: {center: [0.20, 0.05, 0.12], angle_deg: 180, axis: [0, 0, 1]}
  - line: {to: [0.0, 0.10, 0.12]}
  - arc: {center: [0.0, 0.05, 0.12], angle_deg: 180, axis: [0, 0, 1]}
