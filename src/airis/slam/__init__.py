"""Dual-lidar inertial SLAM (HSDLIO), paper 05 of the book: Xiao, Yu, Liu, Qu & Ma (2022),
"High-Precision SLAM Based on the Tight Coupling of Dual Lidar Inertial Odometry for
Multi-Scene Applications".

What is implemented, by the paper's equations:

* Eq. 1-2: the IMU state and its propagation (:mod:`airis.slam.imu_propagation`), used for
  the registration's start and for deskewing both sweeps (:mod:`airis.slam.deskew`);
* Eq. 3: IMU preintegration, per-sample δt (ERRATA 05), in gtsam, with an independent numpy
  form as the test oracle (:mod:`airis.slam.preintegration`);
* Eq. 4: the curvature of LeGO-LOAM's range-image features (:mod:`airis.slam.features`;
  ERRATA 05: the printed form has no norm, LOAM's has; both are options, the default is
  LeGO-LOAM's unnormalised form, the one its threshold is made for);
* Eq. 5-6: L2 into L1 (θ = −77.94° about y, H = (−0.177, 0, −0.213) m) and Sec. 3.3.2's
  adaptive time synchronisation on stamps only (:mod:`airis.slam.sync`);
* Eq. 7: the IMU under L1 by translation only, x_I garbled in print (ERRATA 05): a
  parameter, default −0.063 m (:mod:`airis.slam.extrinsics`);
* Eq. 8-9: the fixed-lag smoother over IMU states with IMU factors (Eq. 9's residual) and
  the lidar factors, marginalising what leaves the window (:mod:`airis.slam.smoother`);
* Sec. 3.2: GPS factors only when the position covariance exceeds the fix's, or the UKF
  (:mod:`airis.slam.gps_fusion`, :mod:`airis.slam.gps_ukf`);
* Eq. 10: the closure error "RTE" (ERRATA 05: the start-to-end distance), with ATE and RPE
  (:mod:`airis.slam.metrics`, :mod:`airis.core.trajectory_metrics`).

ERRATA 05's omitted values (window 3 s, keyframes 0.5 m / 0.2 rad, noise values, voxel
sizes, UKF parameters) are named options (:class:`airis.slam.options.EstimatorOptions` and
the modules' option classes). The data are private: every experiment runs on the simulated
reconstructions in ``airis/data/slam`` (:mod:`airis.slam.simulate`).
"""
