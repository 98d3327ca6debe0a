# Path C - raster (zig-zag) over a 0.20 x 0.16 m area, e.g. gluing or inspection:
# frequent direction changes; the tool stops at each of the ten corners.
name: C
description: zig-zag raster, 5 passes of 0.20 m spaced 0.04 m, at 0.10 m height
start: {position: [0.0, 0.0, 0.10], orientation: [1, 0, 0, 0]}
segments:
  - line: {to: [0.20, 0.00, 0.10]}
  - line: {to: [0.20, 0.04, 0.10]}
  - line: {to: [0.00, 0.04, 0.10]}
  - line: {to: [0.00, 0.08, 0.10]}
  - line: {to: [0.20, 0.08, 0.10]}
  - line: {to: [0.20, 0.12, 0.10]}
  - line: {to: [0.00, 0.12, 0.10]}
  - line: {to: [0.00, 0.16, 0.10]}
  - line: {to: [0.20, 0.16, 0.10]}
  - line: {to: [0.00, 0.00, 0.10]}
