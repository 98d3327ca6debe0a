"""Mobile-manipulator motion planning with manipulability maximization, joint limits and
self-collision avoidance — Leoro & Hsiao, paper 01 of the book (work in progress, issue 3).

Implemented so far (pure functions, tested):
    * :mod:`~airis.mobile_manipulation.timing` — the self-motion variation factor β(t)
      (Eq. 24) and the velocity-limit scaling α(t) (Eqs. 25-30) with infeasibility
      detection (α_max < α_min), the trapezoidal timing law ṡ(t);
    * :mod:`~airis.mobile_manipulation.weights` — the joint-limit criterion (Eq. 18), the
      weights w_i (Eq. 17), the self-collision criterion (Eqs. 19-22) and the product of
      collision weights (Eq. 23), the normalization T_q;
    * :mod:`~airis.mobile_manipulation.task` — the quaternion orientation error (Eqs.
      31-32) and the task-space law (Eq. 33), the paper's Lissajous path (Sec. 5.4);
    * :mod:`~airis.mobile_manipulation.planner` — the control loop of Eqs. 6-12 with the
      weights, β and α, on any :class:`airis.core.mobile_manipulator.MobileManipulator`.

    * :mod:`~airis.mobile_manipulation.run` — the Lissajous and ellipse (Sec. 5.5)
      scenarios, TUM tasks, the JSON summary; :mod:`~airis.mobile_manipulation.plot` and
      :mod:`~airis.mobile_manipulation.reproduce` — Figs. 7-11-like panels and Fig. 9.

Still to do for issue 3: coal link-to-platform distances as the general self-collision
option, the QP baseline, the omni-base and URDF-arm runs through the CLI, the 3-D replay,
and the 200 µs/step goal (now ~1.0 ms, mostly the manipulability gradients).

ERRATA 01 choices: Eq. 31's scalar part is Δs = s_c s_d + v_dᵀ v_c (the scalar of
Q_d ⊗ Q_c⁻¹; as printed, aligned quaternions give Δs = −1 and the loop is unstable); Eq. 14's
sign is + (see :mod:`airis.core.manipulability`).
"""
