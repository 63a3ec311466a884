"""Physical parameters of the body-mass-rotor-fluid system and their derived coefficients.

Notation follows Vetchanin & Kilin (2017), Section 2. The body frame O1 xi eta has its
origin at the centre of mass of the body + rotor, hence ``M xi_b + m_r xi_r = 0`` and
``M eta_b + m_r eta_r = 0``; :class:`Parameters` refuses values that break it.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

#: The paper's physical parameters, in the order used everywhere (files, JSON, CLI).
NAMES = ("M", "I", "m", "m_r", "I_r", "lambda1", "lambda2", "lambda6",
         "xi_b", "eta_b", "xi_r", "eta_r", "rho", "Gamma", "mu", "nu")

_POSITIVE = ("M", "I", "m", "m_r", "I_r", "rho")          # masses, inertias, fluid density
_NON_NEGATIVE = ("lambda1", "lambda2", "lambda6")       # added masses and added inertia

# Tolerance on the centre-of-mass constraint, relative to M|xi_b| + m_r|xi_r| (and 1).
_COM_TOL = 1e-12


class ParameterError(ValueError):
    """An invalid parameter value; the message names the parameter."""


@dataclass(frozen=True)
class Parameters:
    """Immutable, validated parameter set (paper Section 2).

    Parameters
    ----------
    M, I : body mass and central moment of inertia
    m : mass of the moving internal particle
    m_r, I_r : rotor mass and its central moment of inertia
    lambda1, lambda2, lambda6 : added masses and added moment of inertia of the fluid
    xi_b, eta_b : body centre of mass in the body frame
    xi_r, eta_r : rotor centre of mass in the body frame
    rho : fluid density;  Gamma : circulation around the body
    mu, nu : hydrodynamic asymmetry coefficients (zeta = rho Gamma mu, chi = rho Gamma nu)
    """

    M: float
    I: float
    m: float
    m_r: float
    I_r: float
    lambda1: float
    lambda2: float
    lambda6: float
    xi_b: float = 0.0
    eta_b: float = 0.0
    xi_r: float = 0.0
    eta_r: float = 0.0
    rho: float = 1.0
    Gamma: float = 0.0
    mu: float = 0.0
    nu: float = 0.0
    name: str = field(default="custom", compare=False)

    def __post_init__(self):
        for key in NAMES:
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParameterError(f"parameter {key}: expected a number, got {value!r}")
            if not math.isfinite(value):
                raise ParameterError(f"parameter {key}: must be finite, got {value}")
            object.__setattr__(self, key, float(value))
        for key in _POSITIVE:
            if getattr(self, key) <= 0.0:
                raise ParameterError(f"parameter {key}: must be > 0, got {getattr(self, key)}")
        for key in _NON_NEGATIVE:
            if getattr(self, key) < 0.0:
                raise ParameterError(f"parameter {key}: must be >= 0, got {getattr(self, key)}")
        for b, r in (("xi_b", "xi_r"), ("eta_b", "eta_r")):
            mb, mr = self.M * getattr(self, b), self.m_r * getattr(self, r)
            if abs(mb + mr) > _COM_TOL * max(1.0, abs(mb) + abs(mr)):
                raise ParameterError(
                    f"parameter {b}: the body frame is centred on the body+rotor centre of mass, "
                    f"so M*{b} + m_r*{r} must be 0 (got {mb + mr:.3g}); use Parameters.centred()")

    # -- construction ---------------------------------------------------------------
    @classmethod
    def from_dict(cls, values: dict, name: str = "custom") -> "Parameters":
        """Build from a mapping of the names in :data:`NAMES`; unknown names are rejected."""
        unknown = sorted(set(values) - set(NAMES))
        if unknown:
            raise ParameterError(f"parameter {unknown[0]}: unknown name (known: {', '.join(NAMES)})")
        missing = [k for k in NAMES[:8] if k not in values]
        if missing:
            raise ParameterError(f"parameter {missing[0]}: missing")
        return cls(**values, name=name)

    @classmethod
    def centred(cls, *, xi_r: float = 0.0, eta_r: float = 0.0, **values) -> "Parameters":
        """Build with the body's centre of mass placed so that M xi_b + m_r xi_r = 0."""
        M, m_r = values["M"], values["m_r"]
        return cls(xi_b=-m_r * xi_r / M, eta_b=-m_r * eta_r / M, xi_r=xi_r, eta_r=eta_r, **values)

    def to_dict(self) -> dict:
        """The sixteen physical parameters by name (the results-file contract)."""
        return {k: getattr(self, k) for k in NAMES}

    def replace(self, **changes) -> "Parameters":
        """A copy with some values changed (validated again)."""
        unknown = sorted(set(changes) - set(NAMES) - {"name"})
        if unknown:
            raise ParameterError(f"parameter {unknown[0]}: unknown name")
        return dataclasses.replace(self, **changes)

    # -- derived coefficients (Section 2 and eq. polar_eq) ----------------------------
    @property
    def a1(self) -> float:
        return self.M + self.m + self.m_r + self.lambda1

    @property
    def a2(self) -> float:
        return self.M + self.m + self.m_r + self.lambda2

    @property
    def b_bar(self) -> float:
        """b - m(xi^2 + eta^2): the part of b that does not move with the mass (eq. polar_eq)."""
        return (self.M * (self.xi_b**2 + self.eta_b**2) + self.I
                + self.m_r * (self.xi_r**2 + self.eta_r**2) + self.I_r + self.lambda6)

    def b(self, xi: float, eta: float) -> float:
        return self.b_bar + self.m * (xi**2 + eta**2)

    @property
    def lam(self) -> float:
        """lambda = rho Gamma (the paper's lambda; 'lambda' is a Python keyword)."""
        return self.rho * self.Gamma

    @property
    def zeta(self) -> float:
        return self.rho * self.Gamma * self.mu

    @property
    def chi(self) -> float:
        return self.rho * self.Gamma * self.nu

    @property
    def sigma(self) -> float:
        """sigma = sqrt(chi^2 + zeta^2) (eq. polar_eq)."""
        return math.hypot(self.chi, self.zeta)

    @property
    def phi_bar(self) -> float:
        """phi_bar with chi = sigma sin phi_bar, zeta = sigma cos phi_bar (atan2, docs/model-notes.md)."""
        return math.atan2(self.chi, self.zeta)

    @property
    def rest_centre(self) -> tuple[float, float]:
        """Centre (zeta/lambda, -chi/lambda) = (mu, -nu) of the rest circle (Prop. 4.1, eq. fixed)."""
        return (self.mu, -self.nu)

    @property
    def rest_radius(self) -> float:
        """Radius sigma/|lambda| = sqrt(mu^2 + nu^2) of the rest circle, independent of Gamma."""
        return math.hypot(self.mu, self.nu)

    @property
    def rest_level_set(self) -> tuple[float, float, float]:
        """(p_x, p_y, K) of a body started at rest at the origin with alpha = 0 (Section 4.1)."""
        return (-self.chi, -self.zeta, 0.0)


# -- named sets ---------------------------------------------------------------------
def fig3() -> Parameters:
    """The paper's dimensionless Fig. 3 set (Appendix A).

    chi = 0.1, zeta = 0.2, lambda = 1, I_r = m = 1, b_bar = 2 are the paper's. The paper leaves
    the rest free because partial stabilisation does not depend on it; we choose rho = Gamma = 1
    (so mu = zeta = 0.2, nu = chi = 0.1), M = 1, m_r = 0.5, lambda1 = 0.5, lambda2 = 1.5
    (a1 = 3, a2 = 4: a1 != a2 so the body is hydrodynamically asymmetric), I = lambda6 = 0.5
    with both centres of mass at the origin, which gives b_bar = I + I_r + lambda6 = 2.
    """
    return Parameters(M=1.0, I=0.5, m=1.0, m_r=0.5, I_r=1.0, lambda1=0.5, lambda2=1.5,
                      lambda6=0.5, rho=1.0, Gamma=1.0, mu=0.2, nu=0.1, name="fig3")


def ellipse(a: float = 1.0, b: float = 0.5, *, rho: float = 1.0, Gamma: float = 1.0,
            mu: float = 0.15, nu: float = 0.05) -> Parameters:
    """A physical elliptic body of semi-axes a (along xi) and b, in a fluid of density rho.

    Added masses are the standard ones of an ellipse, lambda1 = pi rho b^2,
    lambda2 = pi rho a^2, lambda6 = pi rho (a^2 - b^2)^2 / 8 (docs/model-notes.md). With
    m_f = pi rho a b the mass of the fluid the ellipse displaces, the shell has M = m_f / 2, the
    internal mass m = 0.1 m_f and the rotor m_r = 0.2 m_f, set off-centre along xi (so the
    shell's own centre of mass moves the other way): the body weighs M + m + m_r = 0.8 m_f.
    It is not neutrally buoyant, and need not be: the planar model has no gravity, so only
    these masses (and the added masses) enter it.
    mu, nu are abstract asymmetry coefficients: an ellipse about its centre has mu = nu = 0,
    so the defaults stand for a slightly asymmetric profile.
    """
    area = math.pi * a * b
    M = 0.5 * rho * area
    m = 0.1 * rho * area
    m_r = 0.2 * rho * area
    r_rotor = 0.25 * b
    return Parameters.centred(
        M=M, I=M * (a**2 + b**2) / 4, m=m, m_r=m_r, I_r=0.5 * m_r * r_rotor**2,
        lambda1=math.pi * rho * b**2, lambda2=math.pi * rho * a**2,
        lambda6=math.pi * rho * (a**2 - b**2) ** 2 / 8,
        xi_r=0.2 * a, rho=rho, Gamma=Gamma, mu=mu, nu=nu, name="ellipse")


NAMED = {"fig3": fig3, "ellipse": ellipse}


def named(name: str) -> Parameters:
    """A named parameter set (``fig3`` or ``ellipse``)."""
    try:
        return NAMED[name]()
    except KeyError:
        raise ParameterError(f"parameter set: unknown set {name!r} (known: {', '.join(NAMED)})") from None
