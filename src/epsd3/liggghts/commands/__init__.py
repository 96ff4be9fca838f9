"""The script commands epsd3 runs, one module per command group.

Each module holds the handlers of one group of LIGGGHTS commands and a table ``COMMANDS``
from command name to handler (:data:`~epsd3.liggghts.commands.common.Handler`,
``handler(runner, cmd)``). :data:`COMMANDS` here composes them, and the runner
(:class:`~epsd3.liggghts.script.ScriptRunner`) dispatches on it. A new command is a function in
its group's module and a row in that module's table; a new group is a module and an entry in
``GROUPS`` below.
"""

from __future__ import annotations

from epsd3.liggghts.commands import (
    atoms,
    box,
    computes,
    contact,
    dumps,
    fixes,
    groups,
    read_data,
    run,
    run_settings,
    setup,
    thermo,
    write_data,
)
from epsd3.liggghts.commands.common import Handler

#: The command groups, in the order of a typical script.
GROUPS = (setup, box, read_data, groups, atoms, contact, fixes, run_settings, computes, thermo,
          dumps, run, write_data)

#: Every command the runner knows, name -> handler.
COMMANDS: dict[str, Handler] = {name: handler for group in GROUPS
                                for name, handler in group.COMMANDS.items()}
