"""The controllers of the shared control loop (:mod:`airis.mobile_manipulation.loop`),
one per file behind the :class:`~airis.mobile_manipulation.controllers.base.Controller`
protocol: ``"paper"`` (the paper's weighted pseudo-inverse law,
:mod:`~airis.mobile_manipulation.controllers.paper`) and ``"qp"`` (the QP resolved-rate
peer baseline, :mod:`~airis.mobile_manipulation.controllers.qp`)."""
