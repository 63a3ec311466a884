"""Run ``ocp ARGS`` with one phase held open, for the signal tests.

    python phase_harness.py PHASE MARKER ARGS...

PHASE is screen, hops, polish (a search's task in its worker processes), sweep (a sweep's solve
in its workers), check (the full-model check) or plot (drawing into the staged result folder).
The phase's function writes MARKER on entry and sleeps a minute before doing its real work, so a
signal sent after MARKER appears lands inside that phase. Worker processes are forked: they
inherit the patched function. (The compile phase needs no patch: a slow compiler, OCP_CC.)
"""
import functools
import sys
import time
from pathlib import Path

HELD = {"screen": ("fluid_ocp.ocp.search.runs", "screen"),
        "hops": ("fluid_ocp.ocp.search.runs", "hop"),
        "polish": ("fluid_ocp.ocp.search.runs", "polish"),
        "sweep": ("fluid_ocp.problems.sweep", "run_task"),
        "check": ("fluid_ocp.problems.solve", "_full_check"),
        "plot": ("fluid_ocp.cli.plots", "save_result_plots")}


def hold(module_name: str, name: str, marker: Path) -> None:
    import importlib

    module = importlib.import_module(module_name)
    real = getattr(module, name)

    @functools.wraps(real)            # same module and name: it pickles to workers by reference
    def held(*args, **kwargs):
        marker.write_text(name)
        time.sleep(60)
        return real(*args, **kwargs)
    setattr(module, name, held)


if __name__ == "__main__":
    phase, marker, *args = sys.argv[1:]
    if phase in HELD:
        hold(*HELD[phase], Path(marker))
    from fluid_ocp.cli.main import main

    sys.exit(main(args))
