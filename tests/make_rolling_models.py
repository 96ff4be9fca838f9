"""Regenerate the LIGGGHTS 3.8.0 reference cases of ``cdt``, ``epsd2`` and ``epsd``.

Run from the project root with ``liggghts`` (3.8.0) on PATH::

    python tests/make_rolling_models.py

Each deck of :func:`deck` is a reference script of :mod:`epsd3.testing.reference_case` with its
``rolling_friction epsd3`` replaced by the model, the properties it does not read removed (cdt
and epsd2 read only ``coefficientRollingFriction``, epsd no ``rollingStiffness``: its prefactor
is 2.25) and the run shortened: a sphere rolling on a
plane (``roll_plane_base``; once more with a spin about all three axes), a sphere kicked at
rest (``rest_kick_small``) and a two-sphere pair with a mixed spin, with and without
``torsionTorque`` (``pair_mixed_on``). LIGGGHTS runs
it in a scratch folder; the script ``in.<model>_<scene>``, its dumps (trajectory and, for the
pair, ``compute pair/gran/local`` with the history columns, gzip-compressed) and a
``case.json`` (:func:`describe`: the base case and what changed, for
``ReferenceCase.build``) are stored in the shipped case folder
``src/epsd3/testing/cases/<model>_<scene>/``. ``tests/test_rolling_models.py`` runs the same
script with ``epsd3 run`` and compares every column with these files, on any machine.
"""

from __future__ import annotations

import gzip
import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from epsd3.liggghts.dump_read import read_dump_text
from epsd3.testing.reference_case import CASES as OUT
from epsd3.testing.reference_case import reference

MODELS = ("cdt", "epsd2", "epsd")
#: scene -> (reference case, steps, torsionTorque kept). The runs are short but reach the
#: regimes that matter: the rolling sphere's first 3000 steps hold the spin-up from its
#: initial slip and steady rolling at the cap; the kicked sphere's rocking (epsd2) or
#: chatter (cdt); the pair's contact twists and rolls while the central force holds it.
SCENES = {
    "roll": ("roll_plane_base", 3000, False),
    "kick": ("rest_kick_small", 3000, False),
    "pair": ("pair_mixed_on", 1500, False),
    "pair_torsion": ("pair_mixed_on", 1500, True),
    "spin": ("roll_plane_base", 3000, False),
}
#: scene -> (line text, replacement): the spinning sphere rolls with a spin about all three
#: axes, so that w on the wall has three components (with one, cdt's wall and pair orders of
#: multiplication give the same bits and the binary could not tell them apart).
EDITS = {"spin": ("omegax 0.0 omegay 50.0 omegaz 0.0", "omegax 5.0 omegay 50.0 omegaz 8.0")}
#: scene -> the initial spin (rad/s) of each atom its edit sets, for :func:`describe`.
SPINS = {"spin": [[5.0, 50.0, 8.0]]}
#: model -> the properties of the reference scripts it does not read (their lines are removed).
UNREAD = {"cdt": ("coefficientRollingViscousDamping", "rollingStiffness"),
          "epsd2": ("coefficientRollingViscousDamping", "rollingStiffness"),
          "epsd": ("rollingStiffness",)}


def deck(model: str, scene: str) -> str:
    """The input script of ``model`` in ``scene``."""
    case, steps, torsion = SCENES[scene]
    text = reference(case).deck
    text = "".join(line for line in text.splitlines(keepends=True)
                   if not any(name in line for name in UNREAD[model]))
    text = text.replace("rolling_friction epsd3", f"rolling_friction {model}")
    if not torsion:
        text = text.replace(" torsionTorque on", "")
    if scene in EDITS:
        old, new = EDITS[scene]
        assert old in text
        text = text.replace(old, new)
    text, n = re.subn(r"^run \d+$", f"run {steps}", text, flags=re.M)
    assert n == 1 and f"rolling_friction {model}" in text
    if model == "cdt":  # no history of its own: pair/gran/local has 26 columns, not 29
        text = re.sub(r" c_pgl\[2[7-9]\]", "", text)
        text = text.replace(" %.17g" * 28 + '"', " %.17g" * 25 + '"')
    return f"# {model} in {scene}: written by tests/make_rolling_models.py\n" + text


def describe(model: str, scene: str) -> dict:
    """The ``case.json`` of ``model`` in ``scene``: the base case and what the deck changed."""
    case, steps, torsion = SCENES[scene]
    base = reference(case).case
    out = {"kind": "rolling_model",
           "description": f"rolling_friction {model} in {scene}: the deck of {case} with its "
                          f"rolling model replaced, run {steps} steps",
           "liggghts_version": base["liggghts_version"], "base": case, "steps": steps,
           "model": {"rolling_friction": model,
                     "torsionTorque": bool(torsion and base["model"]["torsionTorque"])},
           "dumps": {("contacts" if name == "dump.contacts" else "traj"): f"{name}.gz"
                     for name in dump_names(scene)}}
    if scene in SPINS:
        out["omega"] = SPINS[scene]
    return out


def dump_names(scene: str) -> tuple[str, ...]:
    """The dump files the deck of ``scene`` writes."""
    return ("dump.atoms", "dump.contacts") if scene.startswith("pair") else ("dump.traj",)


def parse_dump(text: str) -> dict[int, np.ndarray]:
    """Step -> rows (n, columns) of a LIGGGHTS text dump (``dump custom`` or ``local``), every
    column as float64 in header order (read by :func:`epsd3.liggghts.dump_read.read_dump_text`).
    """
    return {f.step: np.stack([np.asarray(v, dtype=np.float64) for v in f.columns.values()],
                             axis=1) for f in read_dump_text(text)}


def stored(model: str, scene: str, name: str) -> str:
    """The text of a stored LIGGGHTS dump."""
    return gzip.decompress((OUT / f"{model}_{scene}" / f"{name}.gz").read_bytes()).decode()


def main() -> int:
    liggghts = shutil.which("liggghts")
    if liggghts is None:
        print("liggghts is not on PATH (apt-get install liggghts)", file=sys.stderr)
        return 1
    for model in MODELS:
        for scene in SCENES:
            folder = OUT / f"{model}_{scene}"
            folder.mkdir(parents=True, exist_ok=True)
            text = deck(model, scene)
            (folder / f"in.{model}_{scene}").write_text(text)
            (folder / "case.json").write_text(json.dumps(describe(model, scene), indent=1) + "\n")
            with tempfile.TemporaryDirectory() as tmp:
                (Path(tmp) / "in.deck").write_text(text)
                done = subprocess.run([liggghts, "-in", "in.deck", "-log", "none"], cwd=tmp,
                                      capture_output=True, text=True, timeout=600)
                if done.returncode != 0 or "ERROR" in done.stdout:
                    print(done.stdout[-2000:], file=sys.stderr)
                    return 1
                for name in dump_names(scene):
                    data = (Path(tmp) / name).read_bytes()
                    (folder / f"{name}.gz").write_bytes(gzip.compress(data, mtime=0))
            print(f"{model} {scene}: stored {', '.join(dump_names(scene))}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
