"""Linear tangent steering by Legendre collocation (degree 3): MUMPS's old default against now.

    python benchmarks/literature_mumps.py [--intervals 200,300]

From the engine's former default start (u = 0, T at the middle of its bounds) with IPOPT's
default MUMPS column permutation (mumps_permuting_scaling = 7), from the same start with the
engine's setting (0), and from the engine's default guess; no retries. Prints IPOPT's message,
T and CPU seconds per run. (N = 400 with the old setting had not ended after 10 minutes.)
"""

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fluid_ocp import ocp  # noqa: E402
from literature_problems import steering  # noqa: E402


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--intervals", default="200,300")
    args = parser.parse_args(argv)
    pr = steering().problem
    old = ocp.linear_guess(pr, tf=0.5 * sum(pr.tf_bounds), u=[0.0])
    runs = (("old MUMPS default, old start", old, {"mumps_permuting_scaling": 7}),
            ("engine now, old start", old, None), ("engine now, default guess", None, None))
    for n in (int(v) for v in args.intervals.split(",")):
        for label, guess, ipopt in runs:
            start = time.process_time()
            sol = ocp.solve(pr, method="collocation", intervals=n, guess=guess, ipopt=ipopt,
                            retry=ocp.Retry(count=0), verify=False)
            print(f"N={n} {label}: {sol.message}; T = {sol.tf:.8f}; "
                  f"CPU {time.process_time() - start:.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
