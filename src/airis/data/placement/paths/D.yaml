# Path D - vertical "D" with tool re-orientation, e.g. a weld seam over a curved part:
# a vertical line, a half circle in the x-z plane, a pure re-orientation at the end.
# Orientations are xyzw: [1,0,0,0] points the tool down; the others tilt it by
# +/-20 deg about the world x axis.
name: D
description: vertical line and half circle (radius 0.10 m) in the x-z plane, tool tilting +/-20 deg
start: {position: [0.0, 0.0, 0.05], orientation: [1, 0, 0, 0]}
segments:
  - line: {to: [0.0, 0.0, 0.25], orientation_to: [0.984808, 0, 0, -0.173648]}
  - arc: {center: [0.0, 0.0, 0.15], angle_deg: 180, axis: [0, 1, 0],
          orientation_to: [0.984808, 0, 0, 0.173648]}
  - line: {to: [0.0, 0.0, 0.05], orientation_to: [1, 0, 0, 0]}
