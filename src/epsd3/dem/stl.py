"""STL files as LIGGGHTS 3.8.0's ``fix mesh/surface`` reads them (``src/input_mesh_tri.cpp``).

LIGGGHTS decides the format from the first line (up to its first NUL byte, as a C string
ends): a file whose first line does not start with the word ``solid`` is binary (80-byte
header, a 32-bit facet count, 50 bytes per facet of float32 normal and corners, widened to
double), any other is ASCII, read line by line (``#`` starts a comment; ``solid``/
``endsolid``, ``facet normal``/``endfacet``, ``outer loop``/``endloop`` and ``vertex X Y Z``
read with ``atof``, each misplaced keyword an error naming it). The binary data is read with
trimesh (``trimesh.exchange.stl``); the ASCII text follows LIGGGHTS' own line reader, since
trimesh's ASCII reader is case-insensitive, merges solids by name, tells binary from ASCII by
the file length and keeps no line numbers, and LIGGGHTS identifies facets by their line
(``element_exclusion_list``, its messages). A binary file whose header starts with a NUL
byte or the word ``solid`` is thus read as ASCII, as LIGGGHTS reads it (usually to an empty
mesh, refused at the first run).

Each facet then passes LIGGGHTS' filters in its order (``InputMeshTri`` and
``MultiNodeMesh::addElement``): the exclusion list (facet lines of an ASCII file, facet
numbers from 1 of a binary one, walked with LIGGGHTS' cursor), the ``region`` (all three
corners), the degenerate test (two corners equal to ``precision`` in every coordinate, the
facet dropped silently) and, with ``heal auto_remove_duplicates``, the duplicate test
(all three corners shared with an earlier facet). These act on the nodes as read, before
``scale``, ``move`` and ``rotate``.
"""

from __future__ import annotations

import io
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from epsd3.cnumber import atof
from epsd3.errors import ParseError, UnsupportedError
from epsd3.lexer import read_script_bytes

__all__ = ["EPSILON_PRECISION", "MAX_STL_BYTES", "StlFacets", "equal_nodes", "read_stl"]

#: ``EPSILON_PRECISION`` of ``src/multi_node_mesh.h``: LIGGGHTS' default ``precision`` (m).
EPSILON_PRECISION = 1e-8
#: Largest mesh file epsd3 reads (bytes); 20 million binary facets.
MAX_STL_BYTES = 1 << 30
_BINARY_FACET = 50  # bytes: 12 float32 and a 16-bit attribute


@dataclass(frozen=True)
class StlFacets:
    """The facets of an STL file that LIGGGHTS keeps, in its element order.

    Attributes
    ----------
    nodes : numpy.ndarray of float64, shape (n, 3, 3)
        Corners [facet, corner, xyz] in m, as read (before ``scale``, ``move``, ``rotate``).
    lines : numpy.ndarray of int64, shape (n,)
        LIGGGHTS' ``lineNo`` of each facet: the line of its ``facet`` keyword (ASCII) or its
        number from 1 (binary).
    binary : bool
        Whether the file was read as binary.
    """

    nodes: np.ndarray
    lines: np.ndarray
    binary: bool


def equal_nodes(a: np.ndarray, b: np.ndarray, precision: float) -> np.ndarray:
    """``MultiNodeMesh::nodesAreEqual``: every coordinate equal to ``precision``.

    ``MathExtraLiggghts::compDouble``: equal values, or a difference strictly inside
    ``(-precision, precision)``.

    Parameters
    ----------
    a, b : numpy.ndarray, shape (..., 3)
        Nodes in m.
    precision : float
        Tolerance in m.

    Returns
    -------
    numpy.ndarray of bool, shape (...)
    """
    d = a - b
    return ((a == b) | ((d < precision) & (d > -precision))).all(axis=-1)


def _error(name: str, message: str, line: int | None = None,
           text: str | None = None) -> ParseError:
    return ParseError(message, path=name, line=line, text=text)


def _ascii_facets(name: str, data: bytes) -> tuple[list[list[list[float]]], list[int]]:
    """The facets of an ASCII STL, read as ``InputMeshTri::meshtrifile_stl``: their corners
    and the lines of their ``facet`` keywords."""
    corrupt = "Corrupt or unknown STL file: "
    facets: list[list[list[float]]] = []
    lines: list[int] = []
    solid = facet = loop = False
    vertices: list[list[float]] = []
    facet_line = 0
    for number, raw in enumerate(data.decode("latin-1").split("\n"), start=1):
        text = raw.split("\0", 1)[0].rstrip()  # a C string ends at its first NUL
        if text.endswith("&"):
            raise UnsupportedError("an STL line ending in '&', which LIGGGHTS joins with the "
                                   "next: epsd3 does not join STL lines (remove the '&')",
                                   path=name, line=number, text=raw)
        words = text.split("#", 1)[0].split()
        if not words:
            continue
        key = words[0]

        def fail(what: str, number: int = number, raw: str = raw) -> ParseError:
            return _error(name, corrupt + what, number, raw)

        if key == "solid":
            if solid:
                raise fail("New solid object begins without closing prior solid object.")
            solid = True
        elif key == "endsolid":
            if not solid:
                raise fail("End of solid object found, but no begin.")
            solid = False
        elif key == "facet":
            if facet:
                raise fail("New facet begins without closing prior facet.")
            if not solid:
                raise fail("New facet begins outside solid object.")
            facet, facet_line = True, number
            if len(words) < 2 or words[1] != "normal":
                raise fail("Facet normal not defined.")
        elif key == "endfacet":
            if not facet:
                raise fail("End of facet found, but no begin.")
            facet = False
            if len(vertices) != 3:
                raise fail("Number of vertices not equal to three (no triangle).")
            facets.append(vertices)
            lines.append(facet_line)
        elif key == "outer":
            if loop:
                raise fail("New outer loop begins without closing prior outer loop.")
            if not facet:
                raise fail("New outer loop begins outside facet.")
            loop, vertices = True, []
        elif key == "endloop":
            if not loop:
                raise fail("End of outer loop found, but no begin.")
            loop = False
        elif key == "vertex":
            if not loop:
                raise fail("Vertex found outside a loop.")
            if len(words) < 4:
                raise UnsupportedError("an STL vertex with fewer than three coordinates: "
                                       "LIGGGHTS 3.8.0 reads past the line's end",
                                       path=name, line=number, text=raw)
            vertices.append([atof(w) for w in words[1:4]])
            if len(vertices) > 3:
                raise fail("Can not have more than 3 vertices in a facet (only triangular "
                           "meshes supported).")
    return facets, lines


def _binary_facets(name: str, data: bytes) -> np.ndarray:
    """The corners of a binary STL (``meshtrifile_stl_binary``), read with trimesh: as many
    facets as the header counts, widened from float32 to double."""
    count = int.from_bytes(data[80:84], "little") if len(data) >= 84 else 0
    need = 84 + _BINARY_FACET * count
    if count == 0 or len(data) < need:  # LIGGGHTS reads on to the file's end for 0 facets
        raise _error(name, "Corrupt STL file: Error in reading binary STL file. (the header "
                           f"counts {count} facets, the file holds "
                           f"{max(len(data) - 84, 0) // _BINARY_FACET})")
    blob = io.BytesIO(data[:need])  # LIGGGHTS ignores what follows the counted facets
    import trimesh  # on first use: 0.3 s of start-up that decks without binary STL skip

    loaded = trimesh.exchange.stl.load_stl_binary(blob)
    return np.asarray(loaded["vertices"], dtype=np.float64).reshape(-1, 3, 3)


def _first_word(text: str) -> str | None:
    """The first word of a line as ``Input::nextword`` cuts it (a quoted text is one word),
    after ``parse_nonlammps`` drops a ``#`` comment; None for no word."""
    body = text.split("\0", 1)[0].split("#", 1)[0].strip()
    if not body:
        return None
    if body[0] in "\"'":
        end = body.find(body[0], 1)
        return body[1:end] if end > 0 else body[1:]
    return body.split()[0]


def _vtk_facets(name: str, data: bytes, refuse: Callable[..., ParseError]) -> StlFacets:
    """A legacy-VTK mesh file: ``InputMeshTri::meshtrifile_vtk``'s header checks, which count
    only lines with a word (a ``#`` header line is a comment) and compare the third line's
    first word with ``ASCII`` and the fourth's with ``DATASET UNSTRUCTURED_GRID`` (one word:
    only a quoted line passes). A file that passes them is refused as not followed; one that
    ends before its third line is an empty mesh, as in LIGGGHTS."""
    words = [w for w in map(_first_word, data.decode("latin-1").split("\n")) if w is not None]
    if len(words) >= 3 and words[2] != "ASCII":
        raise _error(name, "Expecting ASCII VTK mesh file, cannot continue")
    if len(words) >= 4 and words[3] != "DATASET UNSTRUCTURED_GRID":
        raise _error(name, "Expecting ASCII VTK unstructured grid mesh file, cannot continue")
    if len(words) >= 4:
        raise refuse(f"mesh file {name}: the legacy-VTK meshes LIGGGHTS 3.8.0 reads (a quoted "
                     "\"DATASET UNSTRUCTURED_GRID\" line) are not read by epsd3; convert the "
                     "file to STL", UnsupportedError)
    return StlFacets(np.zeros((0, 3, 3)), np.zeros(0, np.int64), False)


def _exclusion_walk(keys: Sequence[int], exclusions: Sequence[int],
                    skip_repeats: bool) -> np.ndarray:
    """Which facets LIGGGHTS' exclusion cursor drops (``InputMeshTri``: the sorted list is
    walked once; a facet is dropped when its key equals the current entry, which then
    advances, in ASCII files also past repeats of itself)."""
    drop = np.zeros(len(keys), dtype=bool)
    size = len(exclusions)
    if not size:
        return drop
    cursor = 0
    for k, key in enumerate(keys):
        if key == exclusions[cursor]:
            drop[k] = True
            if cursor < size - 1:
                cursor += 1
                while (skip_repeats and exclusions[cursor - 1] == exclusions[cursor]
                       and cursor < size - 1):
                    cursor += 1
    return drop


def _centres(nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centre and bounding radius of each facet as ``MultiNodeMesh::addElement``."""
    centre = ((0.0 + nodes[:, 0]) + nodes[:, 1]) + nodes[:, 2]
    centre = (1.0 / 3.0) * centre
    rb = np.sqrt(((centre[:, None, :] - nodes) ** 2).sum(axis=-1)).max(axis=1)
    return centre, rb


def _duplicates(nodes: np.ndarray, precision: float) -> np.ndarray:
    """``heal auto_remove_duplicates``: facets whose three corners an earlier kept facet
    shares (``nSharedNodes == 3``, its bounding spheres overlapping)."""
    centre, rb = _centres(nodes)
    keep = np.ones(len(nodes), dtype=bool)
    for n in range(1, len(nodes)):
        prev = np.flatnonzero(keep[:n])
        d = centre[prev] - centre[n]
        near = prev[(d * d).sum(axis=1) <= (rb[prev] + rb[n]) ** 2]
        if not near.size:
            continue
        shared = equal_nodes(nodes[near][:, :, None, :], nodes[n][None, None, :, :],
                             precision).sum(axis=(1, 2))
        if (shared == 3).any():
            keep[n] = False
    return ~keep


def read_stl(path: str | os.PathLike[str], *, precision: float = EPSILON_PRECISION,
             exclusions: Sequence[int] = (), heal: bool = False,
             keep: Callable[[np.ndarray], np.ndarray] | None = None,
             shown: str | None = None, line: int | None = None,
             text: str | None = None) -> StlFacets:
    """Read an STL file as ``fix mesh/surface`` does.

    Parameters
    ----------
    path : path-like
        The file (``.stl`` or ``.STL``).
    precision : float, default :data:`EPSILON_PRECISION`
        ``precision`` of the fix (m): corners closer in every coordinate are equal.
    exclusions : sequence of int
        ``element_exclusion_list read``: sorted facet lines (ASCII) or numbers (binary).
    heal : bool
        ``heal auto_remove_duplicates``.
    keep : callable, optional
        ``region``: ``keep(points (3, m)) -> bool (m,)``; a facet stays when all three
        corners are kept.
    shown, line, text : optional
        The command that reads the file, for the messages about the file itself.

    Returns
    -------
    StlFacets

    Raises
    ------
    ParseError
        With LIGGGHTS' messages, in its order (``InputMeshTri::meshtrifile``, whose first
        check, a name shorter than five characters, is the caller's: it reads the name as
        written): a file that cannot be opened (``Cannot open mesh file``), a name that ends
        neither in ``stl`` nor ``vtk`` (in either case), and the ``Corrupt or unknown STL
        file`` errors, with the file's line.
    UnsupportedError
        A legacy-VTK mesh file (``.vtk``) that LIGGGHTS would read; the others get
        LIGGGHTS' errors (:func:`_vtk_facets`).
    """
    name = os.fspath(path)

    def refuse(message: str, cls: type[ParseError] = ParseError) -> ParseError:
        return cls(message, path=shown, line=line, text=text)

    data = read_script_bytes(path, limit=MAX_STL_BYTES, shown=shown, line=line, text=text,
                             kind="mesh file")
    if name[-3:] in ("vtk", "VTK"):
        return _vtk_facets(name, data, refuse)
    if name[-3:] not in ("stl", "STL"):
        raise refuse("Illegal command, need either an STL file or a VTK file as input for "
                     "triangular mesh.")
    first = data.split(b"\n", 1)[0].split(b"\0", 1)[0].split(b"#", 1)[0].split()
    binary = bool(first) and first[0] != b"solid"
    if binary:
        nodes = _binary_facets(name, data)
        keys = np.arange(1, len(nodes) + 1, dtype=np.int64)
    else:
        facets, facet_lines = _ascii_facets(name, data)
        nodes = np.array(facets, dtype=np.float64).reshape(-1, 3, 3)
        keys = np.array(facet_lines, dtype=np.int64)
    drop = _exclusion_walk(keys.tolist(), sorted(exclusions), skip_repeats=not binary)
    if keep is not None and len(nodes):
        inside = keep(nodes.reshape(-1, 3).T).reshape(-1, 3).all(axis=1)
        drop |= ~inside
    nodes, keys = nodes[~drop], keys[~drop]
    degenerate = (equal_nodes(nodes[:, 0], nodes[:, 1], precision)
                  | equal_nodes(nodes[:, 1], nodes[:, 2], precision)
                  | equal_nodes(nodes[:, 0], nodes[:, 2], precision))
    nodes, keys = nodes[~degenerate], keys[~degenerate]
    if heal and len(nodes):
        dup = _duplicates(nodes, precision)
        nodes, keys = nodes[~dup], keys[~dup]
    return StlFacets(np.ascontiguousarray(nodes), keys, binary)
