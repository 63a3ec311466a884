"""Analytic partial-stabilization controls of Vetchanin & Kilin (2017), Section 4.

``rho_const`` (Appendix A: the mass on a circle rho = rho_bar) and ``phi_const`` (Appendix B:
the mass on a body line phi = phi0) return a :class:`HoldingControl` whose ``inputs(t)`` feed
``models.full.simulate``; ``regions`` says where and for how long holding is possible, and
``longest_holding`` the longest run of the circle scheme within bounds on Omega and s'.
"""
from .appendix_a import rho_const
from .appendix_b import phi_const
from .control import ControlSamples, HoldingControl
from .geometry import PointGeometry, point_geometry
from .longest import LongestHolding, longest_holding
from .regions import classify, holding_time, indefinite_holding_possible

__all__ = ["rho_const", "phi_const", "ControlSamples", "HoldingControl", "PointGeometry",
           "point_geometry", "classify", "holding_time", "indefinite_holding_possible",
           "LongestHolding", "longest_holding"]
