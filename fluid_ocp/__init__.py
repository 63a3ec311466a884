"""fluid-ocp: optimal control of a body in an ideal fluid, steered by an internal mass and a
rotor, with circulation (Vetchanin & Kilin 2017).

The names a script or a notebook starts from, all of :mod:`fluid_ocp.problems`::

    import fluid_ocp

    spec = fluid_ocp.load_problem("transfer-circle")     # a named problem, or a .toml file
    out = fluid_ocp.solve(spec, starts=1)                # an Outcome: record, tables, Solution
    out.save("results/mine")                             # the files `ocp solve --no-plots` writes
    again = fluid_ocp.load("results/mine")               # the Outcome back, its Solution named
    again.solution.state("x")
    ds = fluid_ocp.load_sweep("results/transfer-circle-sweep")   # xarray.Dataset (extra [data])

The engine is :mod:`fluid_ocp.ocp`, the model :mod:`fluid_ocp.models`, the command line
:mod:`fluid_ocp.cli`. Each name here is imported on first use, so ``import fluid_ocp.ocp`` loads
nothing else.
"""
from __future__ import annotations

__all__ = ["Outcome", "ProblemError", "__version__", "from_dict", "load", "load_problem",
           "load_sweep", "names", "solve"]


def __getattr__(name: str):
    if name in ("load", "load_sweep"):
        from fluid_ocp.problems import results

        return getattr(results, name)
    if name in ("solve", "Outcome"):
        from fluid_ocp.problems import solve

        return getattr(solve, name)
    if name in ("load_problem", "from_dict", "names", "ProblemError", "__version__"):
        from fluid_ocp import problems

        return getattr(problems, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
