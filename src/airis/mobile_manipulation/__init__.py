"""Mobile-manipulator motion planning with manipulability maximization, joint limits and
self-collision avoidance — Leoro & Hsiao, paper 01 of the book (issue 3).

The system contract: :mod:`~airis.mobile_manipulation.options` (``Options``),
:mod:`~airis.mobile_manipulation.pipeline` (``run(options, progress) -> Result``),
:mod:`~airis.mobile_manipulation.result` (``to_json``, ``write``) and
:mod:`~airis.mobile_manipulation.reproduce` (``section``). Beside them:

    * :mod:`~airis.mobile_manipulation.mobile_manipulator` — the kinematic model of Sec. 2
      (Eqs. 1-5) on Pinocchio, the ITRI robot of Table 1 and URDF arms on a platform;
    * :mod:`~airis.mobile_manipulation.manipulability` — Ω_a, Ω_{p+a}, Ω_MM (Eqs. 13-16)
      and their gradients, the maxima that normalize them;
    * :mod:`~airis.mobile_manipulation.self_collision` — coal's arm-body-to-platform
      clearances; :mod:`~airis.mobile_manipulation.collision_pairs` — the pairs a
      controller keeps apart (the paper's elbow/wrist planes of Sec. 5.2, coal's, none);
    * :mod:`~airis.mobile_manipulation.timing` — the self-motion variation factor β(t)
      (Eq. 24) and the velocity-limit scaling α(t) (Eqs. 25-30) with infeasibility
      detection (α_max < α_min), the trapezoidal timing law ṡ(t);
    * :mod:`~airis.mobile_manipulation.weights` — the joint-limit criterion (Eq. 18), the
      weights w_i (Eq. 17), the self-collision criterion (Eqs. 19-22) and the product of
      weights (Eq. 23);
    * :mod:`~airis.mobile_manipulation.task` — the quaternion orientation error (Eqs.
      31-32) and the task-space law (Eq. 33), the Lissajous path (Sec. 5.4) and the
      elliptic arc (Sec. 5.5); :mod:`~airis.mobile_manipulation.objectives` — the
      objectives F of Fig. 9 and ∇F (Eq. 16);
    * :mod:`~airis.mobile_manipulation.loop` — the one control loop (sense, command,
      integrate) behind the :class:`~airis.mobile_manipulation.controllers.base.Controller`
      protocol: :mod:`~airis.mobile_manipulation.controllers.paper` (the paper's law, Eqs.
      6-12 with the weights, β and α) and :mod:`~airis.mobile_manipulation.controllers.qp`
      (the peer baseline: a QP resolved-rate controller, Haviland et al.'s approach, with
      position and self-collision dampers);
    * :mod:`~airis.mobile_manipulation.scenario` — robot, start and task of a run (the
      paper's tasks or a TUM file); :mod:`~airis.mobile_manipulation.plot` and
      :mod:`~airis.mobile_manipulation.replay` — Figs. 7-11-like panels, Fig. 9 and the
      self-contained 3-D HTML replay.

ERRATA 01 choices: Eq. 31's scalar part is Δs = s_c s_d + v_dᵀ v_c (the scalar of
Q_d ⊗ Q_c⁻¹; as printed, aligned quaternions give Δs = −1 and the loop is unstable); Eq. 14's
sign is + (see :mod:`airis.mobile_manipulation.manipulability`); the lift offset of Table 1
is a = +0.011 m, which reproduces the paper's start poses (printed −0.049).
"""
