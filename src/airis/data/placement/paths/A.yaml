# Path A - pick and place: vertical approach, transfer, vertical descent, dwell, and back.
# Straight lines with sharp corners (the tool stops at every corner) and two dwells.
name: A
description: pick-and-place cycle, 0.25 m transfer at 0.20 m height, 0.5 s dwells
start: {position: [0.0, 0.0, 0.05], orientation: [1, 0, 0, 0]}   # xyzw; tool z points down
segments:
  - line: {to: [0.0, 0.0, 0.20]}
  - line: {to: [0.25, 0.0, 0.20]}
  - line: {to: [0.25, 0.0, 0.05]}
  - dwell: {duration: 0.5}
  - line: {to: [0.25, 0.0, 0.20]}
  - line: {to: [0.0, 0.0, 0.20]}
  - line: {to: [0.0, 0.0, 0.05]}
  - dwell: {duration: 0.5}
