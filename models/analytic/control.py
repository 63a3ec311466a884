"""The result object of the analytic holding controls (Appendices A and B)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..parameters import Parameters
from .geometry import PointGeometry
from .mapping import body_controls, rotor_speed

#: Names of the sampled arrays, in the order of :class:`ControlSamples`.
SAMPLE_NAMES = ("t", "psi", "phi", "rho", "psi_dot", "phi_dot", "rho_dot", "Omega",
                "xi", "eta", "xi_dot", "eta_dot", "alpha")


@dataclass(frozen=True)
class ControlSamples:
    """A holding control sampled at times t (all arrays of the shape of t).

    psi, phi, rho and their rates are the polar variables of eq. polar_eq; Omega is the rotor
    speed (third equation of eq. polar_eq); xi, eta, xi_dot, eta_dot the body-frame mass
    position and velocity; alpha the body angle (mapping below eq. stop).
    """

    t: np.ndarray
    psi: np.ndarray
    phi: np.ndarray
    rho: np.ndarray
    psi_dot: np.ndarray
    phi_dot: np.ndarray
    rho_dot: np.ndarray
    Omega: np.ndarray
    xi: np.ndarray
    eta: np.ndarray
    xi_dot: np.ndarray
    eta_dot: np.ndarray
    alpha: np.ndarray


@dataclass(frozen=True)
class HoldingControl:
    """Controls keeping the body at the point (x, y) with xdot = ydot = 0 (eq. polar_eq).

    Attributes
    ----------
    scheme : {"rho", "phi"}
        "rho": the mass on a circle rho = rho_bar (Appendix A); "phi": on the line
        phi = phi0 (Appendix B).
    regime : str
        Case of the paper's proof, e.g. "A.1" (r < sigma) or "B.2.2.3".
    description : str
        One line on what happens in this regime.
    params : Parameters
    geometry : PointGeometry
    constant : float
        rho_bar (scheme "rho") or phi0 (scheme "phi").
    branch : int or None
        Branch of eq. Phi_sol / Psi_sol (scheme "rho").
    method : {"closed", "ode"}
        How psi(t) (and phi, rho) are computed.
    period : float or None
        Period of the controls where they are periodic.
    end_time : float
        Time at which the solution ends (Omega diverges or rho reaches 0); inf if it exists
        for all t.
    horizon : float
        evaluate() is valid on [0, horizon] (inf for closed forms valid for all t >= 0).
    indefinite : bool
        True if the controls stay bounded for all t >= 0 (holding is possible indefinitely).
    samples : ControlSamples
        The control sampled on a grid covering at least one period (or up to near end_time).
    info : dict
        Regime constants (k, kappa, delta, G, growth factor, ...).

    The arrays of ``samples`` (t, psi, phi, rho, psi_dot, phi_dot, rho_dot, Omega, xi, eta,
    xi_dot, eta_dot, alpha) are also read as attributes: ``control.Omega``.
    """

    scheme: str
    regime: str
    description: str
    params: Parameters
    geometry: PointGeometry
    constant: float
    branch: int | None
    method: str
    period: float | None
    end_time: float
    horizon: float
    indefinite: bool
    polar: Callable = field(repr=False)      # t -> (psi, phi, rho)
    rates: Callable = field(repr=False)      # (psi, phi, rho) -> (psi_dot, phi_dot, rho_dot)
    samples: ControlSamples | None = field(default=None, repr=False)
    info: dict = field(default_factory=dict)

    # -- sampled arrays (the default grid) --------------------------------------------
    def __getattr__(self, name):
        if name in SAMPLE_NAMES and self.samples is not None:
            return getattr(self.samples, name)
        raise AttributeError(name)

    # -- evaluation at arbitrary times ------------------------------------------------
    def evaluate(self, t) -> ControlSamples:
        """The control at times t (array_like, within [0, horizon]).

        Rates come from the scheme's ODE right-hand sides, so xi_dot, eta_dot and Omega are
        exact functions of the state, not finite differences.
        """
        t = np.asarray(t, dtype=float)
        if np.any(t < 0.0) or np.any(t > self.horizon * (1 + 1e-14)):
            raise ValueError(f"t outside [0, {self.horizon}] where this control is computed")
        psi, phi, rho = (np.asarray(a, dtype=float) for a in self.polar(t))
        psi, phi, rho = np.broadcast_arrays(psi, phi, rho)
        psi_dot, phi_dot, rho_dot = (np.broadcast_to(np.asarray(a, dtype=float), psi.shape)
                                     for a in self.rates(psi, phi, rho))
        Omega = rotor_speed(self.params, self.geometry, rho, psi_dot, phi_dot)
        xi, eta, xi_dot, eta_dot, alpha = body_controls(self.geometry, psi, phi, rho, phi_dot, rho_dot)
        return ControlSamples(t=t, psi=psi, phi=phi, rho=rho, psi_dot=psi_dot, phi_dot=phi_dot,
                              rho_dot=rho_dot, Omega=np.asarray(Omega, dtype=float), xi=xi, eta=eta,
                              xi_dot=xi_dot, eta_dot=eta_dot, alpha=alpha)

    def inputs(self, t: float) -> tuple[float, float, float, float, float]:
        """(xi, eta, xi_dot, eta_dot, Omega) at time t: the inputs of ``models.full.simulate``."""
        s = self.evaluate(np.array([t], dtype=float))
        return (float(s.xi[0]), float(s.eta[0]), float(s.xi_dot[0]), float(s.eta_dot[0]),
                float(s.Omega[0]))

    @property
    def alpha0(self) -> float:
        """Body angle at t = 0 (the orientation the body must arrive with)."""
        return float(self.evaluate(np.zeros(1)).alpha[0])


def time_grid(duration: float, end_time: float, samples: int) -> np.ndarray:
    """Sample times: uniform on [0, duration]; clustered towards end_time if it is finite."""
    if math.isfinite(end_time):
        s = np.linspace(0.0, 1.0, samples)[:-1]
        return end_time * (1.0 - (1.0 - s) ** 2)      # last point end_time (1 - 1/samples^2)
    return np.linspace(0.0, duration, samples)


def with_samples(control: HoldingControl, duration: float, samples: int) -> HoldingControl:
    """Attach the default sample grid to a control (dataclass copy)."""
    from dataclasses import replace

    t = time_grid(min(duration, control.horizon), control.end_time, samples)
    t = t[t <= control.horizon]
    return replace(control, samples=control.evaluate(t))
