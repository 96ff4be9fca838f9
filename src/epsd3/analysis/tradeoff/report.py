"""The result of a trade-off ladder and its outputs: a Markdown table, CSV, JSON and a plot.

:class:`Tradeoff` holds the runs of :func:`~epsd3.analysis.tradeoff.runner.tradeoff`, one
:class:`TradeoffRun` each, with the critical time steps and the analytic values of every
configuration. Its errors are against the analytic value where the scene has one, against
the run of the smallest time step of the same configuration (the reference, whose own
convergence, the difference to the second smallest, is reported too) and, for a float32
run, against the float64 run of the same time step and configuration.
"""

from __future__ import annotations

import csv
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from epsd3.analysis.tradeoff.observable import Observable
from epsd3.dem.timestep_advice import TimestepAdvice

__all__ = ["PRECISIONS", "Config", "Tradeoff", "TradeoffRun"]

#: The precisions of the contact laws a ladder can run, float64 (LIGGGHTS') first.
PRECISIONS = ("float64", "float32")
#: One configuration of a ladder: ``(k_fac, rolling, precision)``; None is the scene's own.
Config = tuple[float | None, bool | None, str]


@dataclass(frozen=True)
class TradeoffRun:
    """One run of the ladder.

    One time step of one configuration: what it cost and the final value of every
    observable. Its errors are not stored here; :meth:`Tradeoff.rows` derives them from the
    values of this run, of the reference run and of the analytic solution.

    Attributes
    ----------
    dt : float
        Time step in s.
    k_fac : float or None
        ``rollingStiffness`` (None: the scene's own).
    rolling : bool or None
        Rolling model on/off (None: the scene's own).
    steps : int
        Steps taken.
    wall_time : float
        Seconds spent stepping (run setups included).
    fraction : float
        ``dt`` over the critical time step of the configuration.
    values : dict
        Observable key -> final value (1-D array), None where undefined.
    precision : {"float64", "float32"}
        Of the contact laws.
    """

    dt: float
    k_fac: float | None
    rolling: bool | None
    steps: int
    wall_time: float
    fraction: float
    values: dict[str, np.ndarray | None]
    precision: str = "float64"

    @property
    def config(self) -> Config:
        """``(k_fac, rolling, precision)``."""
        return (self.k_fac, self.rolling, self.precision)


def _error(value: np.ndarray | None, ref: np.ndarray | float | None) -> tuple[float | None, str]:
    """``(error, kind)``: signed relative for scalars, largest deviation over arrays relative
    to the largest reference magnitude; absolute (kind ``"abs"``) where the reference is 0."""
    if value is None or ref is None:
        return None, ""
    r = np.atleast_1d(np.asarray(ref, dtype=np.float64))
    scale = float(np.abs(r).max())
    if value.size == 1 and r.size == 1:
        diff = float(value[0] - r[0])
    else:
        diff = float(np.abs(value - r).max())
    return (diff / scale, "rel") if scale > 0 else (diff, "abs")


@dataclass(frozen=True)
class Tradeoff:
    """Result of :func:`~epsd3.analysis.tradeoff.runner.tradeoff`.

    The outputs: :meth:`rows` (one record per run, with its errors), :meth:`to_markdown`
    (the table printed by ``epsd3 tradeoff``), :meth:`to_csv`, :meth:`to_json` and
    :meth:`plot` (error against wall time).

    Attributes
    ----------
    source : str
        The script or factory.
    observables : tuple of Observable
    runs : tuple of TradeoffRun
        Per configuration, ascending time steps.
    advice : dict
        :data:`Config` ``(k_fac, rolling, precision)`` -> the
        :class:`~epsd3.dem.timestep_advice.TimestepAdvice` of that configuration (its binding
        mode gives the critical time step; both precisions share that of the float64 scene).
    analytic : dict
        :data:`Config` -> the analytic values ({} when the scene has none).
    """

    source: str
    observables: tuple[Observable, ...]
    runs: tuple[TradeoffRun, ...]
    advice: dict[Config, TimestepAdvice]
    analytic: dict[Config, dict[str, float]] = field(default_factory=dict)

    @property
    def configs(self) -> list[Config]:
        """The configurations, in the order of the runs."""
        return list(dict.fromkeys(r.config for r in self.runs))

    @property
    def precisions(self) -> tuple[str, ...]:
        """The precisions of the runs, float64 first."""
        have = {r.precision for r in self.runs}
        return tuple(p for p in PRECISIONS if p in have)

    @property
    def _shows_precision(self) -> bool:
        """Whether the outputs name the precision (not with float64 alone, the default)."""
        return self.precisions != ("float64",)

    @property
    def _compares(self) -> bool:
        """Whether float32 runs have float64 runs to be compared with."""
        return len(self.precisions) > 1

    def reference(self, config: Config) -> TradeoffRun:
        """The run of the smallest time step of a configuration."""
        return min((r for r in self.runs if r.config == config), key=lambda r: r.dt)

    def baseline(self, run: TradeoffRun) -> TradeoffRun | None:
        """The float64 run of the same time step, ``k_fac`` and ``rolling`` as a float32
        ``run`` (None for a float64 run, or when there is no such run)."""
        if run.precision == "float64":
            return None
        return next((r for r in self.runs if r.precision == "float64" and r.dt == run.dt
                     and r.k_fac == run.k_fac and r.rolling == run.rolling), None)

    def convergence(self, config: Config) -> dict[str, tuple[float | None, str, float, float]]:
        """Per observable: the error of the second-smallest time step against the smallest
        (the reference's own convergence), with its kind and the two time steps."""
        runs = sorted((r for r in self.runs if r.config == config), key=lambda r: r.dt)
        if len(runs) < 2:
            return {}
        a, b = runs[0], runs[1]
        return {o.key: (*_error(b.values[o.key], a.values[o.key]), a.dt, b.dt)
                for o in self.observables}

    def rows(self) -> list[dict[str, Any]]:
        """One flat record per run (the CSV rows).

        With float32 runs a ``precision`` field; with both precisions also, per observable,
        ``KEY_err_float64`` (and its kind) against :meth:`baseline`, and
        ``speedup_vs_float64``, the baseline's wall time over the run's (None for float64
        runs).
        """
        show_p, compare = self._shows_precision, self._compares
        out = []
        for run in self.runs:
            ref = self.reference(run.config)
            exact = self.analytic.get(run.config, {})
            row: dict[str, Any] = {"k_fac": run.k_fac, "rolling": run.rolling}
            if show_p:
                row["precision"] = run.precision
            row.update({
                "dt": run.dt, "dt_over_critical": run.fraction,
                "critical_dt": self.advice[run.config].critical_dt, "steps": run.steps,
                "wall_s": run.wall_time, "speedup": ref.wall_time / run.wall_time,
            })
            base = self.baseline(run) if compare else None
            for o in self.observables:
                v = run.values[o.key]
                row[f"{o.key}"] = (float(v[0]) if v is not None and v.size == 1 else None)
                e, kind = _error(v, exact.get(o.key))
                row[f"{o.key}_analytic"] = exact.get(o.key)
                row[f"{o.key}_err_analytic"], row[f"{o.key}_err_analytic_kind"] = e, kind
                e, kind = _error(v, ref.values[o.key])
                row[f"{o.key}_err_ref"], row[f"{o.key}_err_ref_kind"] = e, kind
                if compare:
                    e, kind = (None, "") if base is None else _error(v, base.values[o.key])
                    row[f"{o.key}_err_float64"], row[f"{o.key}_err_float64_kind"] = e, kind
            if compare:
                row["speedup_vs_float64"] = (None if base is None
                                             else base.wall_time / run.wall_time)
            out.append(row)
        return out

    def to_markdown(self) -> str:
        """The table, with a header naming the critical steps, the reference and the analytic
        values, and the reference's own convergence below it."""
        configs = self.configs
        vary_k = len({c[0] for c in configs}) > 1
        vary_r = len({c[1] for c in configs}) > 1
        show_p, compare = self._shows_precision, self._compares
        lines = [f"epsd3 tradeoff: {self.source}", ""]
        for c in configs:
            adv = self.advice[c]
            m = adv.binding
            what = _config_label(c, show_p) or "the scene"
            crit = ("no contact mode" if m is None else
                    f"{m.critical_dt:.4g} s ({m.name}, {m.where})")
            lines.append(f"- {what}: critical time step {crit}; reference = the run at dt = "
                         f"{self.reference(c).dt:.3g} s")
            exact = self.analytic.get(c, {})
            if exact:
                shown = ", ".join(f"{o.label} {exact[o.key]:.6g}" for o in self.observables
                                  if o.key in exact)
                lines.append(f"  analytic (rigid-body sphere rolling to rest): {shown}")
        with_exact = {o.key for o in self.observables
                      if any(o.key in self.analytic.get(c, {}) for c in configs)}
        heads = (["rolling"] if vary_r else []) + (["k_fac"] if vary_k else []) + (
            ["precision"] if compare else []) + ["dt [s]", "dt/dt_c", "steps"]
        for o in self.observables:
            heads += [o.label] if _is_scalar(o) else []
            heads += [f"{o.label} err vs analytic"] if o.key in with_exact else []
            heads.append(f"{o.label} err vs ref")
            heads += [f"{o.label} err vs float64"] if compare else []
        heads += ["wall [s]", "speed-up"] + (["speed-up vs float64"] if compare else [])
        table = ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
        for run, row in zip(self.runs, self.rows(), strict=True):
            ref = self.reference(run.config)
            cells = []
            if vary_r:
                cells.append("on" if run.rolling in (None, True) else "off")
            if vary_k:
                cells.append("-" if run.k_fac is None else f"{run.k_fac:g}")
            if compare:
                cells.append(run.precision)
            cells += [f"{run.dt:.3g}", f"{run.fraction:.3g}", str(run.steps)]
            for o in self.observables:
                if _is_scalar(o):
                    v = row[o.key]
                    cells.append(f"{v:.6g}" if v is not None else
                                 "never" if o.key == "stop" else "-")
                if o.key in with_exact:
                    cells.append(_fmt_err(row[f"{o.key}_err_analytic"],
                                          row[f"{o.key}_err_analytic_kind"]))
                cells.append("(reference)" if run is ref else
                             _fmt_err(row[f"{o.key}_err_ref"], row[f"{o.key}_err_ref_kind"]))
                if compare:
                    cells.append(_fmt_err(row[f"{o.key}_err_float64"],
                                          row[f"{o.key}_err_float64_kind"]))
            cells += [f"{run.wall_time:.3g}", f"{row['speedup']:.3g}"]
            if compare:
                s = row["speedup_vs_float64"]
                cells.append("-" if s is None else f"{s:.3g}")
            table.append("| " + " | ".join(cells) + " |")
        lines += ["", *table, ""]
        for c in configs:
            conv = self.convergence(c)
            if not conv:
                continue
            parts = [f"{o.label} {_fmt_err(conv[o.key][0], conv[o.key][1])}"
                     for o in self.observables]
            dt0, dt1 = next(iter(conv.values()))[2:]
            what = _config_label(c, show_p)
            lines.append(f"Convergence of the reference{' (' + what + ')' if what else ''}: "
                         f"dt = {dt1:.3g} s against dt = {dt0:.3g} s: " + "; ".join(parts))
        lines.append("Errors: relative (signed for single values, largest deviation for "
                     "per-atom values); absolute where the reference is 0.")
        if "float32" in self.precisions:
            lines.append("float32: the contact laws in float32 (positions, velocities, "
                         "histories and sums in float64); not LIGGGHTS.")
        if compare:
            lines.append("err vs float64: against the float64 run of the same dt and "
                         "configuration; speed-up vs float64: its wall time over this run's.")
        return "\n".join(lines) + "\n"

    def to_csv(self, path: str | os.PathLike[str]) -> None:
        """One row per run (:meth:`rows`)."""
        rows = self.rows()
        with open(path, "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
            writer.writeheader()
            for row in rows:
                writer.writerow({k: ("" if v is None else repr(v) if isinstance(v, float) else v)
                                 for k, v in row.items()})

    def to_dict(self) -> dict[str, Any]:
        """Everything as JSON-ready data."""
        configs = []
        for c in self.configs:
            adv = self.advice[c]
            m = adv.binding
            entry: dict[str, Any] = {"k_fac": c[0], "rolling": c[1]}
            if self._shows_precision:
                entry["precision"] = c[2]
            entry.update({
                "critical_dt": adv.critical_dt,
                "binding_mode": None if m is None else m.name,
                "binding_type_pair": None if m is None else m.where,
                "analytic": self.analytic.get(c, {}),
                "convergence": {k: {"error": v[0], "kind": v[1], "dt_reference": v[2],
                                    "dt_compared": v[3]} for k, v in self.convergence(c).items()},
            })
            configs.append(entry)
        return {"source": self.source,
                "observables": [{"key": o.key, "unit": o.unit} for o in self.observables],
                "configs": configs, "runs": self.rows()}

    def to_json(self, path: str | os.PathLike[str]) -> None:
        """:meth:`to_dict` as a JSON file."""
        Path(path).write_text(json.dumps(self.to_dict(), indent=1) + "\n")

    def plot(self, path: str | os.PathLike[str]) -> bool:
        """Error against wall time, log-log, Pareto-optimal runs circled; False without
        matplotlib.

        Solid: against the analytic value (where there is one); dashed: against the
        reference run (itself left out: its error is 0 by definition); dotted crosses: a
        float32 run against the float64 run of the same dt. Markers: circles and squares
        float64, triangles and diamonds float32. Labels: dt over the critical time step.
        """
        try:
            import matplotlib

            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        except ImportError:
            return False
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
        rows = self.rows()
        show_p = self._shows_precision
        for c in self.configs:
            ref = self.reference(c)
            for o in self.observables:
                for against, style in _PLOT_STYLES[c[2]]:
                    key = f"{o.key}_err_{against}"
                    pts = [(run.wall_time, abs(row[key]), run.fraction)
                           for run, row in zip(self.runs, rows, strict=True)
                           if run.config == c and row.get(key) is not None and row[key] != 0
                           and not (against == "ref" and run is ref)]
                    if not pts:
                        continue
                    pts.sort()
                    t, e, f = (np.array(a) for a in zip(*pts, strict=True))
                    what = _config_label(c, show_p)
                    label = (f"{o.label} vs {against}" + (f" ({what})" if what else ""))
                    (line,) = ax.loglog(t, e, style, label=label, alpha=0.8)
                    best = np.minimum.accumulate(e) == e  # not beaten by any cheaper run
                    ax.loglog(t[best], e[best], "o", ms=11, mfc="none", color=line.get_color())
                    for ti, ei, fi in zip(t, e, f, strict=True):
                        ax.annotate(f"{fi:.2g}", (ti, ei), textcoords="offset points",
                                    xytext=(4, 4), fontsize=7)
        ax.set_xlabel("wall time [s]")
        ax.set_ylabel("|error| (relative; absolute where the reference is 0)")
        ax.set_title("epsd3 tradeoff: error against cost (labels: dt / critical dt)",
                     fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
        else:  # one run per configuration and no analytic value: no error to show
            ax.text(0.5, 0.5, "no errors to plot: add time steps or an observable with an "
                    "analytic value", transform=ax.transAxes, ha="center", fontsize=9)
        fig.tight_layout()
        fig.savefig(path, dpi=120)
        plt.close(fig)
        return True


#: Per precision: (error column, matplotlib style) of the plotted curves.
_PLOT_STYLES = {"float64": (("analytic", "o-"), ("ref", "s--")),
                "float32": (("analytic", "^-"), ("ref", "D--"), ("float64", "x:"))}


def _is_scalar(o: Observable) -> bool:
    """Observables with one value per run (shown in the table; the others only as errors)."""
    return o.key in ("stop", "omega", "height") or o.key.startswith("thermo:")


def _config_label(c: Config, show_precision: bool = False) -> str:
    parts = []
    if c[1] is not None:
        parts.append(f"rolling {'on' if c[1] else 'off'}")
    if c[0] is not None:
        parts.append(f"k_fac {c[0]:g}")
    if show_precision:
        parts.append(c[2])
    return ", ".join(parts)


def _fmt_err(e: float | None, kind: str) -> str:
    if e is None:
        return "-"
    return f"{100.0 * e:+.3g} %" if kind == "rel" else f"{e:.3g}"

