# The paper's cell: the robot is mounted on a table and nothing else is in the way.
# World frame: origin on the table top, z up; metres.
name: default
boxes:
  - {name: table, center: [0.0, 0.0, -0.375], size: [3.0, 3.0, 0.75]}
