"""Conformance of a DEM stepper with LIGGGHTS 3.8.0, through the dumps of the shipped decks.

``pytest --pyargs epsd3.conformance --epsd3-stepper 'COMMAND {script}'`` runs the input
script of every shipped reference case with a trajectory (:func:`epsd3.testing.cases`) with
your code (a copy of the deck in a temporary folder; the command runs there and writes the
deck's dumps there), and compares the ``dump custom`` file with LIGGGHTS' run of the same
deck: every state column (x ... tqz) at every dumped step, within the case's tolerance
(``ReferenceCase.tolerance``: 1e-9 of each column's range for the LIGGGHTS runs, epsd3's own
contract, which ``epsd3 run {script}`` meets). ``--epsd3-steps N`` cuts the runs; ``-k NAME``
picks cases.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from epsd3.conformance.plugin import session
from epsd3.conformance.rolling import ConformanceError
from epsd3.conformance.stepper import compare_trajectory, run_stepper
from epsd3.testing.reference_case import cases, reference


@pytest.mark.parametrize("name", cases())
def test_stepper_reproduces_the_liggghts_run(epsd3_stepper: str, name: str,
                                             tmp_path: Path) -> None:
    """The trajectory dump of the deck, column by column, against LIGGGHTS' dump."""
    case = reference(name)
    if "traj" not in case.outputs:
        pytest.skip(f"{name} ships no trajectory (its outputs: {', '.join(case.outputs)})")
    if case.kind == "golden":
        pytest.skip(f"{name} is a golden scene: it ships every 10th step of LIGGGHTS' run, not "
                    "the dumps its deck writes")
    steps = session().steps
    dump = run_stepper(epsd3_stepper, case, tmp_path, steps)
    try:
        compare_trajectory(dump, case, steps)
    except AssertionError as exc:
        if isinstance(exc, ConformanceError):
            raise
        raise ConformanceError(f"the run of {name} differs from LIGGGHTS' "
                               f"({case.description})\n{exc}") from None
