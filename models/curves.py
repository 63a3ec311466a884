"""Curves along which the internal mass moves: rho = (xi(s), eta(s)) in the body frame.

Each curve gives xi, eta and their derivatives in s as CasADi expressions (they also
evaluate on floats), its state limit on s, and a dict form for the results files.
A curve that leaves the body's shell is rejected when it is built.

A curve's numbers (:attr:`Curve.coefficients`, e.g. a circle's radius) may be given as
symbols: the reduced model reads them from its parameter vector, so that one compiled
kernel serves every curve of a kind (:mod:`models.reduced`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca

from .suggest import did_you_mean


class CurveError(ValueError):
    """An invalid mass curve; the message names the offending field."""


@dataclass(frozen=True)
class Shell:
    """The body's shell, an ellipse with semi-axes a (along xi) and b; a circle when a == b."""

    a: float
    b: float

    def __post_init__(self):
        for key in ("a", "b"):
            value = getattr(self, key)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise CurveError(f"shell {key}: must be a finite number > 0, got {value!r}")

    @classmethod
    def circle(cls, radius: float) -> "Shell":
        return cls(radius, radius)

    def contains(self, xi: float, eta: float) -> bool:
        return (xi / self.a) ** 2 + (eta / self.b) ** 2 <= 1.0 + 1e-12


def _finite(owner: str, key: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise CurveError(f"{owner} {key}: expected a finite number, got {value!r}")
    return float(value)


class Curve:
    """Base: subclasses name their :attr:`coefficients`, give their :meth:`values` and define
    :meth:`shape`, (xi, eta) on a scalar s (CasADi SX/MX or float) from those coefficients."""

    kind = "curve"
    s_min = -math.inf
    s_max = math.inf
    moving = True          # False: the mass is fixed in the body (no s, no control s')
    #: Names of the numbers xi(s), eta(s) are made of, in the order of :meth:`values`.
    coefficients: tuple[str, ...] = ()

    def values(self) -> tuple[float, ...]:
        """The curve's numbers in the order of :attr:`coefficients`."""
        raise NotImplementedError(f"{type(self).__name__}.values")

    @staticmethod
    def shape(s, *c):
        """(xi, eta) at s for the coefficients `c` (numbers or symbols)."""
        raise NotImplementedError("Curve.shape")

    def xi_eta(self, s, c=None):
        """(xi, eta) at s, from the curve's own numbers or the coefficients `c`."""
        return self.shape(s, *(self.values() if c is None else c))

    def derivatives(self, s, c=None):
        """(xi, eta, dxi/ds, deta/ds) as CasADi expressions of a symbolic s (coefficients `c`:
        symbols to read the curve's numbers from, or None for its own)."""
        xi, eta = self.xi_eta(s, c)
        return xi, eta, ca.jacobian(xi, s), ca.jacobian(eta, s)

    def function(self) -> ca.Function:
        """``curve(s) -> (xi, eta, dxi, deta)``, numeric evaluation of :meth:`derivatives`."""
        s = ca.SX.sym("s")
        return ca.Function("curve", [s], list(self.derivatives(s)),
                           ["s"], ["xi", "eta", "dxi", "deta"])

    def to_dict(self) -> dict:
        raise NotImplementedError(f"{type(self).__name__}.to_dict")

    def _check_inside(self, shell: Shell | None, points):
        if shell is None:
            return
        for xi, eta in points:
            if not shell.contains(xi, eta):
                raise CurveError(
                    f"curve {self.kind}: the mass reaches ({xi:.4g}, {eta:.4g}), outside the shell "
                    f"(semi-axes {shell.a:.4g}, {shell.b:.4g})")


@dataclass(frozen=True, eq=False)
class Circle(Curve):
    """xi = r0 cos s, eta = r0 sin s (Theorem 3; the cam of Appendix A with rho_bar = r0)."""

    radius: float
    shell: Shell | None = None
    kind = "circle"
    coefficients = ("radius",)

    def __post_init__(self):
        r0 = _finite("curve circle", "radius", self.radius)
        if r0 <= 0:
            raise CurveError(f"curve circle radius: must be > 0, got {r0}")
        # the farthest point from the centre of an ellipse of semi-axes a, b is at max(a, b),
        # the nearest boundary point at min(a, b): a centred circle fits iff r0 <= min(a, b)
        if self.shell is not None and r0 > min(self.shell.a, self.shell.b) * (1 + 1e-12):
            raise CurveError(
                f"curve circle radius: {r0:.4g} leaves the shell (semi-axes "
                f"{self.shell.a:.4g}, {self.shell.b:.4g})")

    def values(self) -> tuple[float, ...]:
        return (self.radius,)

    @staticmethod
    def shape(s, r0):
        return r0 * ca.cos(s), r0 * ca.sin(s)

    def to_dict(self) -> dict:
        return {"type": "circle", "radius": self.radius}


@dataclass(frozen=True, eq=False)
class Slider(Curve):
    """A straight slider: xi = xi0 + s cos(beta), eta = eta0 + s sin(beta), |s| <= s_max.

    beta is in radians. The mass position limit |s| <= s_max is a state limit of the OCP.
    """

    angle: float
    offset: tuple[float, float] = (0.0, 0.0)
    s_max: float = 0.5
    shell: Shell | None = None
    kind = "slider"
    coefficients = ("xi0", "eta0", "cos_beta", "sin_beta")

    def __post_init__(self):
        _finite("curve slider", "angle", self.angle)
        if len(self.offset) != 2:
            raise CurveError("curve slider offset: expected [xi0, eta0]")
        xi0, eta0 = (_finite("curve slider", "offset", v) for v in self.offset)
        object.__setattr__(self, "offset", (xi0, eta0))
        s_max = _finite("curve slider", "s_max", self.s_max)
        if s_max <= 0:
            raise CurveError(f"curve slider s_max: must be > 0, got {s_max}")
        c, s = math.cos(self.angle), math.sin(self.angle)
        # the shell is convex: the segment is inside iff both ends are
        self._check_inside(self.shell, [(xi0 + e * s_max * c, eta0 + e * s_max * s) for e in (-1, 1)])

    @property
    def s_min(self) -> float:  # noqa: D401 - symmetric state limit
        return -self.s_max

    def values(self) -> tuple[float, ...]:
        return (*self.offset, math.cos(self.angle), math.sin(self.angle))

    @staticmethod
    def shape(s, xi0, eta0, cos_beta, sin_beta):
        return xi0 + s * cos_beta, eta0 + s * sin_beta

    def to_dict(self) -> dict:
        return {"type": "slider", "angle": self.angle, "offset": list(self.offset),
                "s_max": self.s_max}


@dataclass(frozen=True, eq=False)
class Reciprocating(Curve):
    """The paper's reciprocating law xi = k1 sin s, eta = k2 sin s (eq. fb_law)."""

    k1: float
    k2: float
    shell: Shell | None = None
    kind = "reciprocating"
    coefficients = ("k1", "k2")

    def __post_init__(self):
        k1 = _finite("curve reciprocating", "k1", self.k1)
        k2 = _finite("curve reciprocating", "k2", self.k2)
        if k1 == 0 and k2 == 0:
            raise CurveError("curve reciprocating k1: k1 and k2 must not both vanish")
        self._check_inside(self.shell, [(k1, k2), (-k1, -k2)])

    def values(self) -> tuple[float, ...]:
        return (self.k1, self.k2)

    @staticmethod
    def shape(s, k1, k2):
        return k1 * ca.sin(s), k2 * ca.sin(s)

    def to_dict(self) -> dict:
        return {"type": "reciprocating", "k1": self.k1, "k2": self.k2}


@dataclass(frozen=True, eq=False)
class Fixed(Curve):
    """The mass fixed at the point (xi, eta) of the body (Theorem 1, Section 3.1).

    Not a curve to move along: the reduced model of a fixed mass has the state (x, y, alpha)
    and the single control Omega (eq. rot_cont). ``xi_eta`` ignores s, so the full model,
    which carries s, sees a mass that never moves.
    """

    xi: float = 0.0
    eta: float = 0.0
    shell: Shell | None = None
    kind = "fixed"
    coefficients = ("xi", "eta")
    moving = False
    s_min = 0.0
    s_max = 0.0

    def __post_init__(self):
        xi = _finite("curve fixed", "xi", self.xi)
        eta = _finite("curve fixed", "eta", self.eta)
        object.__setattr__(self, "xi", xi)
        object.__setattr__(self, "eta", eta)
        self._check_inside(self.shell, [(xi, eta)])

    def values(self) -> tuple[float, ...]:
        return (self.xi, self.eta)

    @staticmethod
    def shape(s, xi, eta):
        return xi + 0 * s, eta + 0 * s

    def to_dict(self) -> dict:
        return {"type": "fixed", "xi": self.xi, "eta": self.eta}


CURVES = {"circle": Circle, "slider": Slider, "reciprocating": Reciprocating, "fixed": Fixed}


def from_dict(spec: dict, shell: Shell | None = None) -> Curve:
    """Build a curve from its results-file form, e.g. ``{"type": "circle", "radius": 0.3}``."""
    spec = dict(spec)
    kind = spec.pop("type", None)
    if not isinstance(kind, str) or kind not in CURVES:
        raise CurveError(f"curve type: expected one of {', '.join(CURVES)}, got {kind!r}{did_you_mean(kind, CURVES)}")
    cls = CURVES[kind]
    allowed = {f for f in cls.__dataclass_fields__ if f != "shell"}
    unknown = sorted(set(spec) - allowed)
    if unknown:
        raise CurveError(f"curve {kind} {unknown[0]}: unknown key{did_you_mean(unknown[0], sorted(allowed))} "
                         f"(allowed: {', '.join(sorted(allowed))})")
    if "offset" in spec:
        spec["offset"] = tuple(spec["offset"])
    try:
        return cls(**spec, shell=shell)
    except TypeError as exc:  # a missing required field
        raise CurveError(f"curve {kind}: {exc}") from None
