"""Mobile-manipulator motion planning with manipulability maximization, joint limits and
self-collision avoidance — Leoro & Hsiao, paper 01 of the book (issue 3).

Modules:
    * :mod:`~airis.mobile_manipulation.timing` — the self-motion variation factor β(t)
      (Eq. 24) and the velocity-limit scaling α(t) (Eqs. 25-30) with infeasibility
      detection (α_max < α_min), the trapezoidal timing law ṡ(t);
    * :mod:`~airis.mobile_manipulation.weights` — the joint-limit criterion (Eq. 18), the
      weights w_i (Eq. 17), the self-collision criterion (Eqs. 19-22) and the product of
      collision weights (Eq. 23), the normalization T_q;
    * :mod:`~airis.mobile_manipulation.task` — the quaternion orientation error (Eqs.
      31-32) and the task-space law (Eq. 33), the paper's Lissajous path (Sec. 5.4);
    * :mod:`~airis.mobile_manipulation.planner` — the control loop of Eqs. 6-12 with the
      weights, β and α, on any :class:`airis.core.mobile_manipulator.MobileManipulator`;
      self-collision from the paper's elbow/wrist pairs (Sec. 5.2) or from coal's
      arm-body-to-platform distances (:mod:`airis.core.self_collision`);
    * :mod:`~airis.mobile_manipulation.qp` — the peer baseline: a QP resolved-rate
      controller (Haviland et al.'s approach) with position and self-collision dampers;
    * :mod:`~airis.mobile_manipulation.run` — the Lissajous and ellipse (Sec. 5.5)
      scenarios, TUM tasks, the JSON summary; :mod:`~airis.mobile_manipulation.plot` and
      :mod:`~airis.mobile_manipulation.reproduce` — Figs. 7-11-like panels, Fig. 9, the
      self-contained 3-D HTML replay (:mod:`airis.core.replay`) and the report section.

ERRATA 01 choices: Eq. 31's scalar part is Δs = s_c s_d + v_dᵀ v_c (the scalar of
Q_d ⊗ Q_c⁻¹; as printed, aligned quaternions give Δs = −1 and the loop is unstable); Eq. 14's
sign is + (see :mod:`airis.core.manipulability`).
"""
