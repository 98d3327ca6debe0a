# Path B - one full horizontal circle (radius 0.1 m) at constant speed: smooth, no corners.
name: B
description: horizontal circle, radius 0.10 m, at 0.15 m height
start: {position: [0.1, 0.0, 0.15], orientation: [1, 0, 0, 0]}
segments:
  - arc: {center: [0.0, 0.0, 0.15], angle_deg: 360, axis: [0, 0, 1]}
