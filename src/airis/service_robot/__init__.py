"""CHARMIE, the home and healthcare service robot of paper 03 (Ribeiro et al., Appl. Sci. 2021).

Foundation modules of issue 14 (the system's pipeline, CLI and reproduction come next):

* :mod:`~airis.service_robot.omni_base`: the four-wheel omni base (Sec. 2.1.1);
* :mod:`~airis.service_robot.arm`: the arm of Table 1 with the lift (Secs. 2.1.2-2.1.3);
* :mod:`~airis.service_robot.hand`: the tendon hand (Sec. 2.1.3, ERRATA 03: 16 hand joints);
* :mod:`~airis.service_robot.world` and :mod:`~airis.service_robot.worlds`: the world YAML
  (rooms, places, objects, people) over a ROS map, and the reconstructed ``apartment`` and
  ``nursing_home``;
* :mod:`~airis.service_robot.dynamical_system`, :mod:`~airis.service_robot.obstacles`,
  :mod:`~airis.service_robot.people`: the heading dynamics of Eqs. 1-5 (σ_i as the team's
  code or as printed, ERRATA 03), the virtual obstacle map and walking people;
* :mod:`~airis.service_robot.mazes`, :mod:`~airis.service_robot.q_learning`: tabular
  Q-learning of lidar-sector navigation on three mazes, with and without transfer (Fig. 12);
* :mod:`~airis.service_robot.speech`, :mod:`~airis.service_robot.utterances`,
  :mod:`~airis.service_robot.speech_peer`: speech as text (wake word, fuzzy keyword slots,
  a confirmation turn), synthetic noisy utterances and the TF-IDF + SVM peer.

Localisation and the lidar live in core (:mod:`airis.core.amcl`,
:mod:`airis.core.likelihood_field`, :mod:`airis.core.lidar2d`).
"""
