"""`ocp compare`, `ocp figures`, `ocp holdmap`: the paper's analytic holding controls beside the
optimizer's, the paper's figures, and a map of holding times around the rest circle.

Only argument handling and file writing live here; the physics is in problems.compare,
problems.figures and problems.holdmap, the drawing in cli.analysis_plots. Every folder is
assembled under a temporary name and renamed into place (problems.store.staged_folder).
Exit codes: 0 ok, 1 a solve failed (the folder is still written, with its status), 2 bad input.
"""
from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from fluid_ocp.problems.store import (check_destination, csv_text, staged_folder, versions,
                                     write_json_atomic, write_text_atomic)

EXIT_OK, EXIT_FAILED = 0, 1


def _common(p, problem: bool = True):
    if problem:
        p.add_argument("problem", metavar="NAME|FILE.toml", help="a named holding problem or a problem file")
        p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                       help="override a problem key, e.g. bounds.Omega_max=1 (repeatable)")
        p.add_argument("--intervals", type=int, help="number of intervals N of each solve")
        p.add_argument("--max-iter", type=int, help="IPOPT iteration limit")
        p.add_argument("--max-seconds", type=float, help="wall-time limit of each IPOPT run")
        from .args import add_compile_flag, add_quiet_flag

        add_compile_flag(p)
        add_quiet_flag(p)


def add_parsers(sub) -> dict:
    """Add the sub-commands; returns {name: run(args) -> exit code}."""
    p = sub.add_parser(
        "compare", help="optimal vs the paper's analytic holding controls",
        description="Solve the holding problem NAME with the optimizer and compute the paper's "
        "analytic scheme at the same point (circle curve: Appendix A with rho_bar = the radius; "
        "slider through the centre: Appendix B with phi0 = angle + phi_bar). Writes "
        "comparison.json, analytic.csv, optimal_polar.csv, compare.png/.pdf and the optimizer's "
        "result folder optimal/. `ocp compare fig3` is the paper's Fig. 3 case.")
    _common(p)
    p.add_argument("--branch", type=int, choices=(1, 2),
                   help="Appendix-A branch of the analytic member (default: 1 inside the disc, "
                   "the longest run within the bounds outside)")
    p.add_argument("--psi0", type=float, help="initial psi of the analytic member (phi0 outside the disc)")
    p.add_argument("--out", type=Path, help="folder (default results/NAME-compare)")

    f = sub.add_parser(
        "figures", help="the paper's figures (Figs. 2-10) from the code",
        description="Draw the paper's figures from the analytic controls and the named problems: "
        "Fig. 2 regions, Fig. 3 (fig3 problem), Figs. 4-5 (r/sigma = 1.1, beta = 0.5), Fig. 6 "
        "(case B.1.1) and the Appendix-B phase portraits Figs. 7-10. Writes figN.png/.pdf and "
        "figures.json (the numbers of each case).")
    f.add_argument("--out", type=Path, help="folder (default results/figures)")
    f.add_argument("--only", help="comma-separated subset, e.g. fig3,fig5")
    f.add_argument("--format", choices=("png", "pdf", "both"), default="both",
                   help="file formats (default both)")
    from .progress import add_quiet_flag

    add_quiet_flag(f)

    h = sub.add_parser(
        "holdmap", help="longest holding times on a grid around the rest circle",
        description="At each point of a GRID x GRID square around the rest circle, the longest "
        "holding time within the problem's control bounds: the optimizer (hold-longest outside "
        "r = sigma, a hold over --horizon-max inside, reported as indefinite (capped)) beside "
        "the Appendix-A prediction (circle curves). Writes holdmap.csv, holdmap.json, "
        "holdmap.png/.pdf.")
    _common(h)
    h.add_argument("--grid", type=int, default=5, help="points per side (default 5)")
    h.add_argument("--span", type=float, default=2.0,
                   help="half-width of the square in rest radii (default 2)")
    h.add_argument("--horizon-max", type=float, default=None,
                   help="cap of the holding times (default 20)")
    h.add_argument("--out", type=Path, help="folder (default results/NAME-holdmap)")
    return {"compare": run_compare, "figures": run_figures, "holdmap": run_holdmap}


def _spec(args):
    """The problem with --set/--gamma applied; the solver flags checked by its schema."""
    from .args import check_flags, load_spec

    spec = load_spec(args)
    check_flags(spec, args)
    return spec


def _check(args):
    """The flags of these commands that no problem file has."""
    from .args import InputError

    grid = getattr(args, "grid", None)
    if grid is not None and not 1 <= grid <= 50:
        raise InputError(f"--grid: must be in [1, 50], got {grid}")
    for key in ("span", "horizon_max"):
        v = getattr(args, key, None)
        if v is not None and not (math.isfinite(v) and v > 0):
            raise InputError(f"--{key.replace('_', '-')}: must be > 0, got {v}")


def _solve_kwargs(args) -> dict:
    kw = {"intervals": args.intervals, "max_iter": args.max_iter, "max_seconds": args.max_seconds,
          "compile": args.compile}
    return {k: v for k, v in kw.items() if v is not None}


# -- compare -------------------------------------------------------------------------------
def write_comparison(out: Path, comparison, plot: bool = True) -> dict:
    """The compare folder: comparison.json, analytic*.csv, optimal_polar.csv, plots, optimal/."""
    from fluid_ocp.problems.compare import ANALYTIC_COLUMNS, OPTIMAL_POLAR_COLUMNS

    from . import analysis_plots, plots, style

    record = {**comparison.record, "versions": versions()}
    tables = (comparison.analytic_table, comparison.optimal_polar, comparison.matched_table, comparison.best_table)
    record["caption"] = analysis_plots.compare_caption(record, analysis_plots.constant_panels(*tables),
                                                       analysis_plots.difference_shown(*tables[:2], best=tables[3]))
    with staged_folder(out, "compare") as tmp:
        comparison.optimal.save(tmp / "optimal", draw=plots.save_result_plots if plot else None)
        write_json_atomic(tmp / "comparison.json", record)
        write_text_atomic(tmp / "analytic.csv", csv_text(ANALYTIC_COLUMNS, comparison.analytic_table))
        write_text_atomic(tmp / "optimal_polar.csv", csv_text(OPTIMAL_POLAR_COLUMNS, comparison.optimal_polar))
        if comparison.matched_table is not None:
            write_text_atomic(tmp / "analytic_matched.csv", csv_text(ANALYTIC_COLUMNS, comparison.matched_table))
        if comparison.best_table is not None:
            write_text_atomic(tmp / "analytic_best.csv", csv_text(ANALYTIC_COLUMNS, comparison.best_table))
        if plot:
            style.save(analysis_plots.plot_compare(record, comparison.analytic_table, comparison.optimal_polar,
                                                   comparison.matched_table, best=comparison.best_table),
                       tmp, "compare")
    return record


def run_compare(args) -> int:
    from fluid_ocp.problems.compare import compare

    from . import analysis_plots

    _check(args)
    spec = _spec(args)
    out = args.out or Path("results") / f"{spec.name}-compare"
    check_destination(out, "compare")
    from .args import solving
    solving()
    from .progress import Progress

    with Progress(f"{spec.name} compare: optimizer", None, quiet=args.quiet, unit="run") as bar:
        def hook(done, total, best):        # every solve of the comparison adds its runs
            bar.step(best)
        comparison = compare(spec, branch=args.branch, psi0=args.psi0, progress=hook,
                             **_solve_kwargs(args))
    record = write_comparison(out, comparison)
    g, m = record["geometry"], record["methods"]
    print(f"{spec.name}: r/sigma = {g['r_over_sigma']:.4g} ({g['region']}), horizon {record['horizon']:.6g}")
    for key in ("analytic", "analytic_matched", "analytic_best", "optimal"):
        if key in m:
            e = m[key]
            T = "indefinite" if e["indefinite"] else f"{e['holding_time']:.6g}"
            print(f"  {key:<16} {analysis_plots.deviation_text(e, record['tolerance'])}  max|Omega| {e['peak_abs_Omega']:.5g}  "
                  f"max|sdot| {e['peak_abs_sdot']:.5g}  effort {e['effort']:.6g}  holding {T}")
    print(f"  wrote {out}/")
    return EXIT_OK if m["optimal"]["success"] else EXIT_FAILED


# -- figures -------------------------------------------------------------------------------
def run_figures(args) -> int:
    from fluid_ocp.problems.figures import NAMES, figure

    from . import analysis_plots, style
    from .args import InputError

    names = NAMES if not args.only else tuple(n.strip() for n in args.only.split(",") if n.strip())
    unknown = [n for n in names if n not in NAMES]
    if unknown:
        raise InputError(f"--only: unknown figure {unknown[0]!r} (known: {', '.join(NAMES)})")
    formats = ("png", "pdf") if args.format == "both" else (args.format,)
    out = args.out or Path("results") / "figures"
    summary = {}
    from .progress import Progress

    with staged_folder(out, "figures") as tmp, Progress("figures", len(names), quiet=args.quiet, unit="fig") as bar:
        for k, name in enumerate(names):
            d = figure(name)
            style.save(analysis_plots.plot_figure(name, d), tmp, name, formats)
            summary[name] = {k: v for k, v in d.items() if isinstance(v, (int, float, str))}
            bar.write(f"{name}: {d['caption']}")
            bar(k + 1, len(names), note=name)
        write_json_atomic(tmp / "figures.json", {"figures": summary, "versions": versions()})
    print(f"wrote {out}/")
    return EXIT_OK


# -- holdmap -------------------------------------------------------------------------------
def holdmap_csv(rows) -> str:
    from fluid_ocp.problems.holdmap import COLUMNS

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for r in rows:
        w.writerow([("inf" if isinstance(v, float) and math.isinf(v) else repr(v) if isinstance(v, float) else v)
                    for v in (r[c] for c in COLUMNS)])
    return buf.getvalue()


def write_holdmap(out: Path, hm, plot: bool = True):
    from . import analysis_plots, style

    with staged_folder(out, "holdmap") as tmp:
        write_text_atomic(tmp / "holdmap.csv", holdmap_csv(hm.rows))
        write_json_atomic(tmp / "holdmap.json", {**hm.settings, "caption": analysis_plots.holdmap_caption(hm.settings),
                                                 "rows": hm.rows, "versions": versions()})
        if plot:
            style.save(analysis_plots.plot_holdmap(hm.rows, hm.settings), tmp, "holdmap")


def run_holdmap(args) -> int:
    from fluid_ocp.problems.holdmap import DEFAULT_HORIZON_MAX, DEFAULT_INTERVALS, holdmap

    _check(args)
    spec = _spec(args)
    out = args.out or Path("results") / f"{spec.name}-holdmap"
    check_destination(out, "holdmap")
    from .args import solving
    solving()
    kw = _solve_kwargs(args)
    kw.setdefault("intervals", DEFAULT_INTERVALS)

    from .progress import Progress

    bar = Progress(f"{spec.name} holdmap", args.grid ** 2, quiet=args.quiet, unit="point")

    def progress(k, n, row):
        a = "inf" if math.isinf(row["analytic_time"]) else f"{row['analytic_time']:.4g}"
        bar.write(f"  [{k + 1}/{n}] ({row['x']:+.4f}, {row['y']:+.4f}) r/sigma {row['r_over_sigma']:.3f} "
                  f"{row['region']:<7} analytic {a:<8} [{row['analytic_member'] or '-'}] "
                  f"optimal {row['optimal_time']:.4g} ({row['note']})")
        bar(k + 1, n, note=f"optimal {row['optimal_time']:.4g}")
    with bar:
        hm = holdmap(spec, grid=args.grid, span=args.span,
                     horizon_max=args.horizon_max or DEFAULT_HORIZON_MAX, progress=progress, **kw)
    write_holdmap(out, hm)
    failed = [r for r in hm.rows if r["optimal_status"] not in ("solved", "acceptable")]
    print(f"{spec.name}: {len(hm.rows) - len(failed)}/{len(hm.rows)} points solved; wrote {out}/")
    return EXIT_OK if not failed else EXIT_FAILED
