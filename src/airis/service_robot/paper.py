"""What paper 03 (Ribeiro et al., CHARMIE) states in numbers, and the targets issue 14
sets where the paper has none (ERRATA 03: "No benchmark numbers: success rates,
collisions and timings must be defined by us"), for the reproduction's tables."""

from __future__ import annotations

#: Sec. 2.1-2.2: the robot's figures the simulation uses
ROBOT = {
    "base across corners (m)": 0.54,
    "omni wheels": 4,
    "wheel diameter (mm)": 203,
    "lidar": "Hokuyo URG-04LX: 240°, 0.36°, 0.02–5.6 m, 10 Hz",
    "obstacle range (m)": 1.50,
    "arm joints (Table 1, DH)": 5,
    "hand joints / servos": "16 / 5 (ERRATA 03: the text says 17)",
    "payload (kg)": 0.4,
}

#: issue 14's "Must show" targets (the paper reports none)
TARGETS = {
    "navigation_success_rate": 0.95,
    "navigation_collisions": 0,
    "path_over_optimum": 1.15,
    "global_convergence_rate": 0.95,
    "convergence_within_s": 30.0,
    "position_rmse_m": 0.08,
    "yaw_rmse_deg": 2.0,
    "ik_round_trip_m": 1e-9,
    "fk_agreement": 1e-12,
    "chore_success_rate": 0.90,
    "intent_accuracy": 0.95,
    "slot_f1": 0.90,
}

#: Fig. 12: the mazes are learnt in order, the second and third with the knowledge of
#: the previous one (no numbers printed)
FIG12 = "maze 1 by trial and error; mazes 2 and 3 from the previous maze's Q-table"
