"""``read_data FILE``: the box, the atoms and their velocities from a LIGGGHTS data file.

Mirrors LIGGGHTS 3.8.0's ``src/read_data.cpp`` for atom style granular: the header
(``N atoms``, ``N atom types``, ``xlo xhi`` ..., zero counts of bonds and the like), then the
``Atoms`` section (``id type diameter density x y z [ix iy iz]``) and an optional
``Velocities`` section (``id vx vy vz omegax omegay omegaz``), with LIGGGHTS' messages for
what it refuses. The box is made as by ``create_box``
(:func:`epsd3.liggghts.commands.box.make_box`).
"""

from __future__ import annotations

import os
import re
from typing import TYPE_CHECKING

import numpy as np

from epsd3.cnumber import atoi, atoll
from epsd3.errors import ParseError
from epsd3.lexer import MAX_ATOMS, Command, decode_script, read_script_bytes
from epsd3.liggghts.commands.box import make_box
from epsd3.liggghts.commands.common import SUBSET, Handler
from epsd3.liggghts.dump import resolve

if TYPE_CHECKING:
    from epsd3.liggghts.script import ScriptRunner

#: Largest data file ``read_data`` reads, in bytes.
MAX_DATA_BYTES = 1 << 30


def read_data(runner: ScriptRunner, cmd: Command) -> None:
    """``read_data FILE`` (no keywords): make the box and the atoms of the data file."""
    if runner.box_lo is not None:
        raise cmd.error("Cannot read_data after simulation box is defined")
    if runner.atom_style is None:
        raise cmd.error("atom_style granular must come before read_data")
    if len(cmd.args) != 1:
        raise cmd.unsupported(f"read_data keywords are {SUBSET}: give only the file name")
    path = resolve(runner.folder, cmd.args[0])
    lines = decode_script(read_script_bytes(path, limit=MAX_DATA_BYTES, shown=cmd.path,
                                            line=cmd.line, text=cmd.text,
                                            kind="data file")).split("\n")
    name = os.fspath(path)

    def fail(number: int, message: str) -> ParseError:
        return ParseError(message, path=name, line=number, text=lines[number - 1])

    header: dict[str, float] = {}
    n = 1
    sections: list[tuple[str, int]] = []
    while n < len(lines):
        text = lines[n].split("#", 1)[0].strip()
        n += 1
        if not text:
            continue
        words = text.split()
        if re.fullmatch(r"[A-Z][A-Za-z ]*", text):
            sections.append((text, n))
            break
        tail = " ".join(w for w in words if not re.fullmatch(r"[-+.0-9eE]+", w))
        nums = [w for w in words if re.fullmatch(r"[-+.0-9eE]+", w)]
        if tail in ("atoms", "atom types") and len(nums) == 1:
            # sscanf: BIGINT_FORMAT for atoms, "%d" (an int) for types; "1e400 atoms" is 1 atom
            header[tail] = (atoll if tail == "atoms" else atoi)(nums[0])
        elif tail in ("xlo xhi", "ylo yhi", "zlo zhi") and len(nums) == 2:
            header[tail.split()[0]] = float(nums[0])
            header[tail.split()[1]] = float(nums[1])
        elif tail in ("bonds", "angles", "dihedrals", "impropers", "bond types",
                      "angle types", "dihedral types", "improper types",
                      "extra bond per atom") and len(nums) == 1 and float(nums[0]) == 0:
            pass
        else:
            raise fail(n - 1, f"read_data header line {text!r} is {SUBSET} or unknown")
    if "atom types" not in header or "atoms" not in header:
        raise ParseError("read_data: the header needs 'N atoms' and 'N atom types'",
                         path=name)
    natoms, ntypes = int(header["atoms"]), int(header["atom types"])
    if natoms > MAX_ATOMS or natoms < 0:
        raise cmd.unsupported(f"read_data: {natoms} atoms; epsd3 creates at most "
                              f"{MAX_ATOMS} atoms")
    lo = np.array([header.get(k, -0.5) for k in ("xlo", "ylo", "zlo")])
    hi = np.array([header.get(k, 0.5) for k in ("xhi", "yhi", "zhi")])
    data: dict[str, list[tuple[int, list[str]]]] = {}
    i = sections[0][1] if sections else len(lines)
    current = sections[0][0] if sections else None
    while current is not None:
        if current not in ("Atoms", "Velocities"):
            raise fail(i - 1, f"read_data section {current!r} is {SUBSET} (granular "
                              "data files have Atoms and Velocities)")
        rows: list[tuple[int, list[str]]] = []
        while i < len(lines) and not lines[i].split("#", 1)[0].strip():
            i += 1
        while len(rows) < natoms:
            if i >= len(lines):
                raise ParseError(f"Unexpected end of data file in section {current}",
                                 path=name)
            words = lines[i].split("#", 1)[0].split()
            i += 1
            if not words:
                raise fail(i - 1, f"Unexpected empty line in section {current}")
            rows.append((i, words))
        data[current] = rows
        current = None
        while i < len(lines):
            text = lines[i].split("#", 1)[0].strip()
            i += 1
            if text:
                current = text
                break
    if "Atoms" not in data:
        raise ParseError("read_data: no Atoms section", path=name)
    make_box(runner, cmd, lo, hi, ntypes)
    atoms = np.zeros((natoms, 7))
    for k, (number, words) in enumerate(data["Atoms"]):
        if len(words) not in (7, 10):
            raise fail(number, "Incorrect atom format in data file (granular: id type "
                               "diameter density x y z [ix iy iz])")
        try:
            atoms[k] = [float(w) for w in words[:7]]
        except ValueError:
            raise fail(number, "Incorrect atom format in data file") from None
        if atoms[k, 0] <= 0 or atoms[k, 0] != int(atoms[k, 0]):
            raise fail(number, "Invalid atom ID in Atoms section of data file")
        if not 1 <= atoms[k, 1] <= ntypes:
            raise fail(number, "Invalid atom type in Atoms section of data file")
        if atoms[k, 2] < 0.0:
            raise fail(number, "Invalid radius in Atoms section of data file")
        if atoms[k, 3] <= 0.0:
            raise fail(number, "Invalid density in Atoms section of data file")
    ids = atoms[:, 0].astype(np.int64)
    if np.unique(ids).size != ids.size:
        raise ParseError("Duplicate atom IDs in data file", path=name)
    x = atoms[:, 4:7].T.copy()
    if not np.all((x >= lo[:, None]) & (x < hi[:, None])):
        raise ParseError("Did not assign all atoms correctly: an atom of the data file "
                         "lies outside the box", path=name)
    runner.add_atoms(x, atoms[:, 1].astype(np.int64), ids, atoms[:, 2], atoms[:, 3])
    if "Velocities" in data:
        where = {int(a): k for k, a in enumerate(ids.tolist())}
        for number, words in data["Velocities"]:
            if len(words) != 7:
                raise fail(number, "Incorrect velocity format in data file (granular: "
                                   "id vx vy vz omegax omegay omegaz)")
            try:
                vals = [float(w) for w in words[1:]]
                k = where[int(words[0])]
            except (ValueError, KeyError):
                raise fail(number, "Invalid atom ID in Velocities section of data "
                                   "file") from None
            runner.p.v[:, k] = vals[:3]
            runner.p.omega[:, k] = vals[3:]


COMMANDS: dict[str, Handler] = {"read_data": read_data}
