"""LIGGGHTS 3.8.0's mesh dumps: ``dump mesh/stl`` (alias ``stl``) and ``dump mesh/vtk`` (alias
``mesh/gran/VTK``), the triangles of ``fix mesh/surface`` meshes for ParaView.

``dump ID group mesh/stl N FILE [binary] [local] [MESH ...]`` (``src/dump_mesh_stl.cpp``):
one STL file per output step (``*`` in the name is the step, which LIGGGHTS requires), the
triangles of the listed meshes (all ``fix mesh/surface`` meshes when none is listed) one
after the other, each with its surface normal. The files are written with trimesh
(``trimesh.exchange.stl``): ASCII by default, with every digit of the doubles (LIGGGHTS
prints them with ``%g``, six digits), or ``binary`` (float32, and LIGGGHTS' 80-byte header
``STL File written by LIGGGHTS``), the same bytes as LIGGGHTS' when the values are.

``dump ID group mesh/vtk N FILE [output face|interpolate|original] [MESH ...] FIELD ...``
(``src/dump_mesh_vtk.cpp``, ``src/dump_mesh.cpp``): VTK polydata written with the VTK library,
as LIGGGHTS writes it (the same bytes): three single-precision points per triangle, one
triangle cell each, the meshes one after the other, and the fields as cell data in LIGGGHTS'
order: ``id`` (``meshid``, int), ``vel`` (``v``: the node velocities of a mesh that a ``fix
move/mesh`` moves, averaged onto the cell by VTK's ``vtkPointDataToCellData`` as LIGGGHTS'
``output face`` does; ``interpolate`` moves the cell data onto the points instead,
``original`` keeps both), ``owner`` (the MPI rank, 0), ``area``, ``aedges``/``acorners``
(``active_edges``/``active_corners``: how many of the triangle's edges and corners are
active), ``index`` and ``nneighs``. ``stress``, ``stresscomponents``, ``wear``, ``liquid``,
``distaa`` and ``temp`` write nothing for meshes without stress, liquid-transfer, planar or
temperature data, as in LIGGGHTS (the stress and liquid modules are refused at ``fix
mesh/surface``; ``distaa`` of a ``mesh/surface/planar`` mesh and ``temp`` of a mesh with a
``temperature`` are refused by the dump command: LIGGGHTS reads the one temperature past its
end for every element but the first). ``.vtk`` is legacy polydata, ``.vtp`` XML.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from epsd3.dem.mesh import TriangleMesh
from epsd3.liggghts.dump import Dump
from epsd3.liggghts.dump_vtk import VtkDump, _int64_array, _vtk
from epsd3.liggghts.regions import Region

__all__ = ["MESH_DUMP_STYLES", "STL_HEADER", "VTK_FIELDS", "MeshStlDump", "MeshVtkDump",
           "write_mesh_stl"]

#: The mesh dump styles (LIGGGHTS' aliases included) -> the canonical style.
MESH_DUMP_STYLES = {"mesh/stl": "mesh/stl", "stl": "mesh/stl", "mesh/vtk": "mesh/vtk",
                    "mesh/gran/VTK": "mesh/vtk"}
#: ``DumpMeshSTL::write_header_binary``: the header of a binary STL, padded to 80 bytes.
STL_HEADER = b"STL File written by LIGGGHTS".ljust(80)
#: The fields of ``dump mesh/vtk`` in the order ``DumpMesh::prepare_mbSet`` adds them, with
#: the array name epsd3 writes (None: LIGGGHTS writes nothing for the meshes epsd3 makes).
VTK_FIELDS: dict[str, str | None] = {
    "stress": None, "stresscomponents": None, "id": "meshid", "vel": "v", "wear": None,
    "temp": None, "owner": "owner", "area": "area", "aedges": "active_edges",
    "acorners": "active_corners", "index": "index", "nneighs": "nneighs", "distaa": None,
    "liquid": None,
}


def _stamped(path: Path, pattern: str, step: int, pad: int) -> Path:
    """The file of one output: ``*`` in ``pattern`` replaced by the (padded) step."""
    if "*" not in pattern:
        return path
    stamp = f"{step:0{pad}d}" if pad else str(step)
    return path.with_name(path.name.replace("*", stamp, 1))


def write_mesh_stl(path: Path, nodes: Sequence[np.ndarray], normals: Sequence[np.ndarray], *,
                   binary: bool) -> None:
    """Write triangles to one STL file with trimesh.

    Parameters
    ----------
    path : pathlib.Path
        The file.
    nodes, normals : sequences of numpy.ndarray, shapes (k, 3, 3) and (k, 3)
        The triangles of each mesh in order, and their unit normals.
    binary : bool
        Binary STL (float32, LIGGGHTS' header) instead of ASCII.
    """
    import trimesh  # on first use: 0.3 s of start-up that decks without mesh dumps skip

    nodes = np.concatenate([np.zeros((0, 3, 3)), *nodes])
    normals = np.concatenate([np.zeros((0, 3)), *normals])
    solid = trimesh.Trimesh(vertices=nodes.reshape(-1, 3),
                            faces=np.arange(3 * len(nodes)).reshape(-1, 3),
                            face_normals=normals, process=False,
                            metadata={"name": "LIGGGHTS_STL_EXPORT"})
    path.parent.mkdir(parents=True, exist_ok=True)
    if binary:
        path.write_bytes(STL_HEADER + trimesh.exchange.stl.export_stl(solid)[80:])
    else:
        path.write_text(trimesh.exchange.stl.export_stl_ascii(solid))


class MeshStlDump(Dump):
    """One ``dump ID group mesh/stl N FILE ...``: :class:`~epsd3.liggghts.dump.Dump`'s
    schedule and ``dump_modify`` keywords, STL files.

    ``meshes`` are the ``fix mesh/surface`` IDs in the order written; ``binary`` picks
    binary STL; ``region`` keeps the triangles whose centre it matches; ``ghost`` writes the
    ghost triangles only (none in a serial run without periodic boundaries).
    """

    def __init__(self, *args: object, meshes: tuple[str, ...], binary: bool,
                 region: Region | None = None, ghost: bool = False,
                 **kwargs: object) -> None:
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]
        self.meshes = meshes
        self.binary = binary
        self.region = region
        self.ghost = ghost

    def open(self) -> None:
        """Nothing to open: each output is a file of its own."""

    def close(self) -> None:
        """Nothing to close."""

    def write_meshes(self, step: int, meshes: Sequence[TriangleMesh],
                     extra: Sequence[dict]) -> None:
        """Write one output: the triangles of ``meshes`` at ``step``."""
        path = _stamped(self.path, self.filename, step, self.pad)
        nodes, normals = [], []
        for mesh in meshes:
            keep = np.full(mesh.ntri, not self.ghost)
            if self.region is not None:
                keep &= self.region.match(mesh.center.T)
            nodes.append(mesh.nodes[keep])
            normals.append(mesh.surface_normal[keep])
        write_mesh_stl(path, nodes, normals, binary=self.binary)
        if path not in self.written:
            self.written.append(path)
        self.last_step = step


class MeshVtkDump(VtkDump):
    """One ``dump ID group mesh/vtk N FILE ...``: :class:`~epsd3.liggghts.dump_vtk.VtkDump`'s
    schedule, ``dump_modify`` keywords and writers, the meshes' polydata.

    ``meshes`` are the mesh IDs, ``fields`` the field words in the order given, ``mode``
    the ``output`` keyword: ``face`` (node data averaged onto the cells), ``interpolate``
    (cell data onto the nodes) or ``original``.
    """

    def __init__(self, *args: object, meshes: tuple[str, ...], fields: tuple[str, ...],
                 mode: str = "face", **kwargs: object) -> None:
        super().__init__(*args, **kwargs)
        self.meshes = meshes
        self.fields = fields
        self.mode = mode

    def write_meshes(self, step: int, meshes: Sequence[TriangleMesh],
                     extra: Sequence[dict]) -> None:
        """Write one output; ``extra`` holds per mesh ``moving`` (bool: it has node
        velocities).

        The meshes are merged as ``DumpMeshVTK::write_data`` merges its blocks: the points
        and triangles one mesh after the other, each array named by any mesh made of every
        mesh's values (zeros for a mesh without it), in the order the names first appear.
        """
        vtk = _vtk()
        from vtkmodules.util.numpy_support import numpy_to_vtk

        n = sum(m.ntri for m in meshes)
        nodes = np.concatenate([np.zeros((0, 3, 3)), *(m.nodes for m in meshes)])
        points = vtk.vtkPoints()
        points.SetData(numpy_to_vtk(np.ascontiguousarray(
            nodes.reshape(-1, 3).astype(np.float32)), deep=True))
        cells = vtk.vtkCellArray()  # InsertNextCell's storage: 64-bit offsets, connectivity
        cells.SetData(_int64_array(vtk, np.arange(0, 3 * n + 1, 3)),
                      _int64_array(vtk, np.arange(3 * n)))
        data = vtk.vtkPolyData()
        data.SetPoints(points)
        data.SetPolys(cells)
        blocks = [self._arrays(m, e) for m, e in zip(meshes, extra, strict=True)]
        for kind, target, size in (("cell", data.GetCellData(), 1),
                                   ("point", data.GetPointData(), 3)):
            names: dict[str, tuple] = {}
            for block in blocks:
                for name, values in block[kind].items():
                    names.setdefault(name, (*values.shape[1:], values.dtype))
            for name, (*width, dtype) in names.items():
                parts = [b[kind].get(name, np.zeros((size * m.ntri, *width), dtype))
                         for b, m in zip(blocks, meshes, strict=True)]
                arr = numpy_to_vtk(np.ascontiguousarray(np.concatenate(parts)), deep=True)
                arr.SetName(name)
                target.AddArray(arr)
        if self.mode != "original":  # DumpMeshVTK::write_data
            if self.mode == "face":
                converter = vtk.vtkPointDataToCellData()
                converter.SetPassPointData(0)
            else:
                converter = vtk.vtkCellDataToPointData()
                converter.SetPassCellData(0)
            converter.SetInputData(data)
            converter.Update()
            data = converter.GetOutput()
        path = _stamped(self.path, self.filename, step, self.pad)
        path.parent.mkdir(parents=True, exist_ok=True)
        if self.format == "legacy":
            self._legacy(vtk.vtkPolyDataWriter(), data, path)
        else:
            self._xml(vtk.vtkXMLPolyDataWriter(), data, path)
        if path not in self.written:
            self.written.append(path)
        self.last_step = step

    def _arrays(self, mesh: TriangleMesh, extra: dict) -> dict[str, dict[str, np.ndarray]]:
        """The cell and point arrays of one mesh by name (``DumpMesh::prepare_mbSet``)."""
        n = mesh.ntri
        values = {
            "id": lambda: mesh.ids.astype(np.int32),
            "owner": lambda: np.zeros(n, np.int32),
            "area": lambda: np.asarray(mesh.area, np.float64),
            "aedges": lambda: mesh.edge_active.sum(axis=1).astype(np.int32),
            "acorners": lambda: mesh.corner_active.sum(axis=1).astype(np.int32),
            "index": lambda: np.arange(n, dtype=np.int32),
            "nneighs": lambda: mesh.n_neighs.astype(np.int32),
        }
        cell = {VTK_FIELDS[w]: values[w]() for w in VTK_FIELDS
                if w in self.fields and w in values}
        point = {}
        if "vel" in self.fields and extra["moving"]:
            point["v"] = np.asarray(mesh.node_v, np.float64).reshape(-1, 3)
        return {"cell": cell, "point": point}
