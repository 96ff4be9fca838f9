"""``epsd3 check FILE``: would LIGGGHTS 3.8.0 accept this script, and with which tables?

:func:`check_script` gives one of three verdicts and never a false one:

``"accept"``
    Every command was followed and judged, and LIGGGHTS 3.8.0 runs the script: each
    command's words (:mod:`epsd3.liggghts.grammar`, modelled on LIGGGHTS' parsers), the state it
    needs (IDs, box, groups, regions, variables: the dry run of
    :class:`~epsd3.liggghts.script.ScriptRunner`) and the run-init checks of every ``run``.
``"refuse"``
    LIGGGHTS 3.8.0 stops with ``ERROR`` for certain; the report names the line and gives
    LIGGGHTS' message and a remedy.
``"cannot tell"``
    Some command's effect is not followed by epsd3 (a style or keyword outside what it
    models, a value that needs the run's state, a shell command...); the report names each.

The script is read by the same front end as ``epsd3 run`` (:mod:`epsd3.liggghts.frontend`:
``$`` substitution, ``$(expr)``, loops, ``include``, ``if``). The property side
(``fix ... property/global`` against the contact models in use, ``pair_coeff``, atom types,
walls) is followed by a checker that collects every problem instead of stopping at the
first one as LIGGGHTS does, with the resolved tables per type pair.

One concept per module:

- :mod:`epsd3.analysis.check.report`: the result, :class:`CheckReport`, its
  :class:`~epsd3.analysis.check.report.Problem` findings and
  :class:`~epsd3.analysis.check.report.PairTables`, and their text;
- :mod:`epsd3.analysis.check.properties`: the property checker, which follows the tables,
  contact models and atom types of the script;
- :mod:`epsd3.analysis.check.session`: :func:`check_text`, the backend of the front end that
  judges every command by the grammar, the property checker and the dry run.
"""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

from epsd3.analysis.check.report import (
    VERDICTS,
    CheckReport,
    ContactUse,
    PairTables,
    Problem,
    bare_message,
)
from epsd3.analysis.check.session import check_text
from epsd3.errors import Epsd3Error, ParseError
from epsd3.lexer import decode_script, read_script_bytes

__all__ = ["VERDICTS", "CheckReport", "ContactUse", "PairTables", "Problem", "check_script",
           "check_text"]


def check_script(path: str | os.PathLike[str]) -> CheckReport:
    """Check a LIGGGHTS input script against LIGGGHTS 3.8.0's rules.

    Parameters
    ----------
    path : str or path-like
        The input script.

    Returns
    -------
    CheckReport
        ``.refused`` tells whether LIGGGHTS 3.8.0 would stop with an ERROR;
        ``.problems`` lists every finding with line and remedy; ``.timestep`` is the
        time-step advice for the scene at the first run
        (:func:`epsd3.analysis.advice.advise_script`) when ``epsd3 run`` can build it;
        ``.render()`` is the text report.
    """
    text = decode_script(read_script_bytes(path))
    report = check_text(text, path=os.fspath(path), folder=Path(path).parent)
    if report.refused:
        return replace(report, timestep_note="LIGGGHTS would refuse the script")
    from epsd3.analysis.advice import advise_script  # loads the trade-off machinery: on use

    try:
        return replace(report, timestep=advise_script(path))
    except (Epsd3Error, OSError) as err:
        text = bare_message(err) if isinstance(err, ParseError) else str(err)
        return replace(report, timestep_note=text.splitlines()[0] if text else type(err).__name__)
