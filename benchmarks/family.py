"""A seeded family of physical transfer problems: the search is judged on these, never on one.

Every case is an elliptic shell of semi-axes a = 1 and b (b/a in [0.2, 1]) in a fluid of
density rho = 1, with the standard added masses of the ellipse (lambda1 = pi b^2,
lambda2 = pi a^2, lambda6 = pi (a^2 - b^2)^2 / 8, docs/model-notes.md), a shell of mass
M = f_M pi a b with I = M (a^2 + b^2) / 4, an internal mass m = f_m pi a b, and a rotor of mass
0.2 pi a b off-centre along xi (the body's own centre of mass set against it). The mass moves
on a circle or a slider of several sizes inside the shell; |s'| and |Omega| are bounded over a
decade each; Gamma lies in [-2, 2] with Gamma = 0 exactly in a quarter of the cases; the
target, from rest at the origin, lies at several distances and in every direction (ahead,
beside, behind the body).

The distance is drawn as a swimming time, log-uniform in [4, 30]: the distance that the
fastest gait plan of the library (problems.starts) covers in that time with no circulation,
without its turn. So a
slow body gets a near target and a fast one a far one, and the transfer times stay within a
few tens of time units for every body and every Gamma.

The generator depends on its seed only (numpy's default_rng), never on the search; the cases
it wrote are stored in benchmarks/family/ so that a later change of this file cannot move
the benchmark under the references.

    python benchmarks/family.py --write      # (re)writes benchmarks/family/*.toml
    python benchmarks/family.py --list       # one line per case
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
FOLDER = HERE / "family"
SEED = 2026
COUNT = 24
GAMMA_ZERO = COUNT // 4                 # cases with Gamma = 0 exactly
TF_MAX = 200.0
SWIM = (4.0, 30.0)                      # swimming time of the fastest plan to the target, log-uniform


def _toml_value(v) -> str:
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(float(v)) if isinstance(v, float) else repr(v)


def to_toml(data: dict) -> str:
    """A problem file from a dict of top-level keys and one level of tables."""
    lines = [f"{k} = {_toml_value(v)}" for k, v in data.items() if not isinstance(v, dict)]
    for table, values in data.items():
        if isinstance(values, dict):
            lines += ["", f"[{table}]"] + [f"{k} = {_toml_value(v)}" for k, v in values.items()]
    return "\n".join(lines) + "\n"


def _half_chord(a: float, b: float, angle: float) -> float:
    """Distance from the centre to the ellipse along the direction `angle` (body frame)."""
    return a * b / math.hypot(b * math.cos(angle), a * math.sin(angle))


def case(rng: np.random.Generator, index: int, gamma_zero: bool) -> dict:
    """The problem file (as a dict) of case `index`."""
    a, b = 1.0, float(rng.uniform(0.2, 1.0))
    area = math.pi * a * b
    f_M, f_m = float(rng.uniform(0.3, 0.7)), float(rng.uniform(0.1, 0.4))
    M, m, m_r = f_M * area, f_m * area, 0.2 * area
    xi_r, r_rotor = 0.2 * a, float(rng.uniform(0.25, 0.5)) * b
    params = {
        "M": M, "I": M * (a**2 + b**2) / 4, "m": m, "m_r": m_r, "I_r": 0.5 * m_r * r_rotor**2,
        "lambda1": math.pi * b**2, "lambda2": math.pi * a**2,
        "lambda6": math.pi * (a**2 - b**2) ** 2 / 8,
        "xi_b": -m_r * xi_r / M, "eta_b": 0.0, "xi_r": xi_r, "eta_r": 0.0, "rho": 1.0,
        "Gamma": 0.0 if gamma_zero else float(rng.choice([-1, 1]) * rng.uniform(0.1, 2.0)),
        "mu": float(rng.uniform(0.05, 0.3)), "nu": float(rng.uniform(-0.15, 0.15)),
    }
    circle = bool(rng.integers(2))
    if circle:
        radius = float(rng.uniform(0.3, 0.8)) * b
        curve = {"type": "circle", "radius": radius}
        sdot = float(math.exp(rng.uniform(math.log(0.5), math.log(5.0))))    # rad per time unit
    else:
        angle = float(rng.uniform(-math.pi / 2, math.pi / 2))
        s_max = float(rng.uniform(0.3, 0.8)) * _half_chord(a, b, angle)
        curve = {"type": "slider", "angle": angle, "offset": [0.0, 0.0], "s_max": s_max}
        sdot = float(math.exp(rng.uniform(math.log(0.3), math.log(3.0)))) * s_max  # length per time
    omega = float(math.exp(rng.uniform(math.log(3.0), math.log(30.0))))
    # ahead, beside or behind: any direction; the distance in strokes of the shell
    direction = float(rng.uniform(-math.pi, math.pi))
    swim = float(math.exp(rng.uniform(math.log(SWIM[0]), math.log(SWIM[1]))))
    label = f"family-{index:02d}"
    data = {
        "name": label,
        "description": "",
        "kind": "transfer",
        "parameters": params,
        "shell": {"a": a, "b": b},
        "curve": curve,
        "bounds": {"sdot_max": sdot, "Omega_max": omega},
        "start": {"alpha": 0.0, "s": 0.0},
        "target": {"x": 0.0, "y": 0.0},
        "solver": {"tf_max": TF_MAX},
    }
    distance = _distance(data, direction, swim)
    data["target"] = {"x": distance * math.cos(direction), "y": distance * math.sin(direction)}
    data["description"] = (f"generated transfer {index} (benchmarks/family.py, seed {SEED}): "
                           f"ellipse b/a = {b:.3g}, mass on a {curve['type']}, Gamma = "
                           f"{params['Gamma']:.3g}, target {distance:.3g} at "
                           f"{math.degrees(direction):.0f} deg")
    return data


def _distance(data: dict, direction: float, swim: float) -> float:
    """The distance toward `direction` that the fastest gait plan (problems.starts) covers in
    `swim` time units of swimming (its horizon without the turn): a bisection in log distance,
    since the best gait changes with the distance."""
    import copy

    from fluid_ocp.problems import from_dict
    from fluid_ocp.problems.build import build

    def swimming(distance: float) -> float:
        probe = copy.deepcopy(data)
        probe["target"] = {"x": distance * math.cos(direction), "y": distance * math.sin(direction)}
        probe["solver"] = {"tf_max": 1000.0}
        plans = build(from_dict(probe, "family")).plans
        return plans[0].horizon - plans[0].turn if plans else math.inf

    lo, hi = math.log(1e-5), math.log(10.0)
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if swimming(math.exp(mid)) < swim else (lo, mid)
    return math.exp(0.5 * (lo + hi))


def generate(seed: int = SEED, count: int = COUNT) -> list[dict]:
    """`count` cases from `seed`; Gamma = 0 in count // 4 of them, at seeded positions."""
    rng = np.random.default_rng(seed)
    zero = set(rng.choice(count, size=count // 4, replace=False).tolist())
    return [case(rng, i, i in zero) for i in range(count)]


def files(folder: Path = FOLDER) -> list[Path]:
    """The stored cases, in order."""
    return sorted(Path(folder).glob("family-*.toml"))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help=f"write the cases into {FOLDER}")
    ap.add_argument("--list", action="store_true", help="print one line per case")
    ap.add_argument("--seed", type=int, default=SEED)
    ap.add_argument("--count", type=int, default=COUNT)
    args = ap.parse_args(argv)
    cases = generate(args.seed, args.count)
    if args.write:
        from fluid_ocp.problems import load_problem

        FOLDER.mkdir(exist_ok=True)
        for c in cases:
            path = FOLDER / f"{c['name']}.toml"
            path.write_text(to_toml(c), encoding="utf-8")
            load_problem(str(path))                 # every case is a valid problem file
    if args.list or not args.write:
        for c in cases:
            print(f"{c['name']}: {c['description']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
