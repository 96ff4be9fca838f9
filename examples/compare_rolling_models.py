"""The LIGGGHTS rolling models and epsd3's options on the same three scenes.

Runs :func:`epsd3.analysis.compare.compare` for every registered rolling model (cdt, epsd,
epsd2, epsd3) and for epsd3 with the options that remove its known flaws, and prints the
table: stopping distance of a sphere rolling to rest, rocking of a sphere kicked at rest,
height of a settled box pile and the slope of the heap it collapses into.

By default a quick version (time steps 2e-4 s and 4e-5 s, a pile of 100 spheres, the four
LIGGGHTS models and epsd3 with all options) that runs in about a minute; ``--full`` is the table of ``docs/rolling_models.md`` (time step 1e-5 s, the
400-sphere pile; about half an hour on one core). ``--plot FILE`` also draws the table as
bar charts into FILE (needs matplotlib: ``pip install "epsd3[plot]"``).

    python examples/compare_rolling_models.py [--full] [--plot comparison.png]
"""

from __future__ import annotations

import argparse
import math
import sys

from epsd3.analysis import compare

#: The variants of the quick run.
QUICK = ("epsd3", "epsd", "epsd2", "cdt", "epsd3 + all options")


def main(argv: list[str] | None = None) -> int:
    """Run the comparison and print its table (and plot it when asked)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--full", action="store_true",
                        help="dt = 1e-5 s and the 400-sphere pile (the docs table)")
    parser.add_argument("--plot", metavar="FILE", help="save bar charts of the table to FILE")
    args = parser.parse_args(argv)
    # quick: large safe steps (the sphere's critical step is 1.06e-3 s, the pile's 1.1e-4 s;
    # TimestepWarning above 0.4 of it), a 100-sphere pile settled 0.12 s, collapsed 0.15 s,
    # and the LIGGGHTS models with epsd3 + all options only
    variants = compare.comparison_variants()
    if args.full:
        sizes = dict(dt=1e-5, layers=16, pile_dt=1e-5, settle=0.4, collapse=0.4)
    else:
        sizes = dict(dt=2e-4, layers=4, pile_dt=4e-5, settle=0.12, collapse=0.15)
        variants = tuple(v for v in variants if v.label in QUICK)
    rows = compare.compare(variants, **sizes,
                           progress=lambda what: print(f"running {what}", file=sys.stderr))
    print(f"sphere scenes at dt = {sizes['dt']:g} s; pile of {25 * sizes['layers']} spheres at "
          f"dt = {sizes['pile_dt']:g} s, settled {sizes['settle']:g} s, collapsed "
          f"{sizes['collapse']:g} s\n")
    print(compare.markdown(rows))
    if args.plot:
        plot(rows, args.plot)
        print(f"bar charts written to {args.plot}")
    by_label = {r.label: r for r in rows}
    # epsd is epsd3 with rollingStiffness 2.25, the material's value: the same bits
    assert by_label["epsd"] == compare.Outcome(**{**vars(by_label["epsd3"]), "label": "epsd"})
    assert all(math.isfinite(r.stop_ratio) and r.heap_angle > 0 for r in rows)
    return 0


def plot(rows: list[compare.Outcome], path: str) -> None:
    """Bar charts of the stop ratio, the rest rocking, the heap angle and bed height."""
    import matplotlib.pyplot as plt

    panels = [("stop_ratio", "stop / 0.7 v0²/(rmu g)", False),
              ("rest_omega", "rest |ω| (rad/s)", True),
              ("heap_angle", "heap angle (°)", False),
              ("bed_height", "bed height (m)", False)]
    fig, axes = plt.subplots(1, len(panels), figsize=(4 * len(panels), 4), layout="constrained")
    labels = [r.label for r in rows]
    for ax, (field, title, log) in zip(axes, panels, strict=True):
        ax.bar(range(len(rows)), [getattr(r, field) for r in rows], color="tab:blue")
        ax.set_xticks(range(len(rows)), labels, rotation=60, ha="right", fontsize=8)
        ax.set_title(title)
        if log:
            ax.set_yscale("log")
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    raise SystemExit(main())
