"""CHARMIE, the home and healthcare service robot of paper 03 (Ribeiro et al., Appl. Sci. 2021).

Foundation modules of issue 14: :mod:`~airis.service_robot.omni_base` (the four-wheel omni
base, Sec. 2.1.1), :mod:`~airis.service_robot.arm` (the arm of Table 1 with the lift,
Secs. 2.1.2–2.1.3) and :mod:`~airis.service_robot.hand` (the tendon hand, Sec. 2.1.3,
ERRATA 03: 16 hand joints).
"""
