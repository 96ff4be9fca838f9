"""Safe files (issue 16, item 4): what epsd3 writes and reads can be trusted.

The guard's last good state goes next to the run's outputs into a new file that is never
a planted symlink or an existing file; a write error never replaces the error it reports
(the instability stays first; a dump keeps whole frames and names itself); setup and
``load_checkpoint`` refuse every state that is not finite and physical, with one named
error naming the file (for a checkpoint) and the array.
"""

from __future__ import annotations

import builtins
import errno
import io
import os
import re
import shutil
import tempfile
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

import epsd3.liggghts.dump
from epsd3.analysis.scenes import rolling_sphere
from epsd3.analysis.tradeoff import tradeoff
from epsd3.dem.checkpoint import load_checkpoint, save_checkpoint, state_arrays
from epsd3.errors import CheckpointError, Epsd3Error, InputError, InstabilityError, ParseError
from epsd3.liggghts.script import run_script
from epsd3.testing.reference_case import reference
from scene_bed import bed

DATA = reference("roll_plane_base").folder

# dt = 1e-2 s on purpose (ten times the critical time step): the warning is expected
pytestmark = pytest.mark.filterwarnings("ignore::epsd3.errors.TimestepWarning")


def _unstable_run(guard: object) -> InstabilityError:
    """The rolling sphere at dt = 1e-2 s: stopped within a few steps."""
    with pytest.raises(InstabilityError) as info:
        rolling_sphere(dt=1e-2).run(300, record_every=300, guard=guard)
    return info.value


def _script(folder: Path, *, run: int = 300, dt: str = "1e-2", dumps: bool = False) -> Path:
    """``in.roll_plane_base`` in ``folder`` with another time step and run length."""
    script = folder / "in.roll_plane_base"
    text = (DATA / "in.roll_plane_base").read_text()
    text = re.sub(r"^timestep .*$", f"timestep {dt}", text, flags=re.M)
    text = re.sub(r"^run \d+$", f"run {run}", text, flags=re.M)
    if not dumps:
        text = re.sub(r"^dump.*$", "", text, flags=re.M)
    script.write_text(text)
    return script


# ----------------------------------------------------------------------------- the guard's file
def test_a_planted_symlink_is_never_followed(tmp_path: Path) -> None:
    """A symlink under the name the run will use, to a file of the user: the file stays as
    it was and the state goes to a fresh name beside it (np.savez followed the link)."""
    victim = tmp_path / "precious.txt"
    victim.write_text("keep me")
    planted = tmp_path / "last.npz"
    planted.symlink_to(victim)
    dangling = tmp_path / "last-1.npz"  # a link to where a file would be created
    dangling.symlink_to(tmp_path / "created-by-the-link.npz")
    err = _unstable_run(planted)
    assert victim.read_text() == "keep me"
    assert not (tmp_path / "created-by-the-link.npz").exists()
    assert err.path == str(tmp_path / "last-2.npz") and err.path in str(err)
    assert not Path(err.path).is_symlink()
    again = rolling_sphere(dt=1e-2)
    load_checkpoint(again, err.path)
    assert again.step_count == err.last_good_step


def test_the_default_is_the_current_folder_not_the_temp_folder(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    shared, work = tmp_path / "shared-tmp", tmp_path / "work"
    shared.mkdir()
    work.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(shared))
    monkeypatch.chdir(work)
    err = _unstable_run(True)
    assert list(shared.iterdir()) == []
    assert sorted(p.name for p in work.iterdir()) == [f"epsd3-last-good-{err.last_good_step}.npz"]


def test_a_taken_name_is_never_overwritten(tmp_path: Path) -> None:
    """Two failures into one folder at the same step: two files, the first one intact."""
    first = _unstable_run(tmp_path)
    before = Path(first.path).read_bytes()
    second = _unstable_run(tmp_path)
    assert first.last_good_step == second.last_good_step
    assert Path(first.path).name == f"epsd3-last-good-{first.last_good_step}.npz"
    assert Path(second.path).name == f"epsd3-last-good-{first.last_good_step}-1.npz"
    assert Path(first.path).read_bytes() == before


def test_epsd3_run_writes_the_state_next_to_the_script(tmp_path: Path) -> None:
    script = _script(tmp_path)
    with pytest.raises(ParseError, match="The explicit integration is unstable") as info:
        run_script(script, log=io.StringIO())
    err = info.value.__cause__
    assert isinstance(err, InstabilityError) and Path(err.path).parent == tmp_path


def test_epsd3_tradeoff_writes_no_file(tmp_path: Path) -> None:
    """Its help says so; an unstable rung used to leave epsd3-last-good.npz by the script."""
    script = _script(tmp_path, run=90000, dt="1e-05")
    with pytest.raises(Epsd3Error, match="The explicit integration is unstable"):
        tradeoff(script, dts=[1e-2])
    assert [p.name for p in tmp_path.iterdir()] == [script.name]


# ----------------------------------------------------------------------------- first error wins
def _refuse_writes_in(folder: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Make ``folder`` read-only for this process, as chmod would for a normal user (the
    tests run as root, whom chmod does not stop): opening a file in it to write fails."""
    real_os_open, real_open = os.open, io.open

    def refused(path: object) -> bool:
        return Path(os.fspath(path)).resolve().is_relative_to(folder.resolve())

    def os_open(path: object, flags: int, *args: object, **kw: object) -> int:
        if flags & (os.O_WRONLY | os.O_RDWR) and refused(path):
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), os.fspath(path))
        return real_os_open(path, flags, *args, **kw)

    def py_open(path: object, mode: str = "r", *args: object, **kw: object) -> object:
        if isinstance(path, (str, os.PathLike)) and set(mode) & set("wax+") and refused(path):
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), os.fspath(path))
        return real_open(path, mode, *args, **kw)

    monkeypatch.setattr(os, "open", os_open)
    monkeypatch.setattr(io, "open", py_open)
    monkeypatch.setattr(builtins, "open", py_open)


def test_a_read_only_folder_keeps_the_instability_first(tmp_path: Path,
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    _refuse_writes_in(tmp_path, monkeypatch)
    err = _unstable_run(tmp_path)
    text = str(err)
    assert re.match(r"step \d+: particle 0 \(id 1\) moved .* reduce the time step; the last "
                    r"good state \(step \d+\) could not be saved to .* \(Permission denied\); "
                    r"it is kept in memory, as `state` of this error", text), text
    assert err.path is None and err.state is not None and list(tmp_path.iterdir()) == []


def test_a_read_only_script_folder_keeps_the_diagnosis(tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    script = _script(tmp_path)
    _refuse_writes_in(tmp_path, monkeypatch)
    with pytest.raises(ParseError) as info:
        run_script(script, log=io.StringIO())
    text = str(info.value)
    assert text.startswith(f"{script}:") and "The explicit integration is unstable" in text
    assert "could not be saved" in text and "Permission denied" in text


class _FullDisk(io.FileIO):
    """A file on a disk with room for ``room`` bytes: a write beyond it writes what fits
    and returns the count, the next one fails with ENOSPC (as the operating system does),
    or raises ``stop`` (an interruption between two partial writes)."""

    room = 0
    stop: BaseException | None = None

    def write(self, data: object) -> int:
        free = self.room - self.tell()
        if free <= 0:
            raise self.stop or OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        view = memoryview(data).cast("B")  # type: ignore[arg-type]
        return super().write(view[:free])


def _open_on_full_disk(room: int, stop: BaseException | None = None) -> Callable[..., object]:
    """``open`` as the builtin, on a :class:`_FullDisk` with ``room`` bytes."""

    def fake_open(path: object, mode: str = "r", buffering: int = -1,
                  **kw: object) -> object:
        disk = type("Disk", (_FullDisk,), {"room": room, "stop": stop})
        raw = disk(os.fspath(path), mode.replace("b", "").replace("t", ""))
        if buffering == 0:
            return raw
        buffered = io.BufferedWriter(raw)
        return buffered if "b" in mode else io.TextIOWrapper(buffered, **kw)

    return fake_open


@pytest.fixture(scope="module")
def frames(tmp_path_factory: pytest.TempPathFactory) -> list[str]:
    """The 21 frames of the trajectory dump of 20 steps of ``in.roll_plane_base``."""
    folder = tmp_path_factory.mktemp("good")
    run_script(_script(folder, run=20, dt="1e-05", dumps=True), log=io.StringIO())
    whole = (folder / "dump.traj").read_text()
    frames = ["ITEM: TIMESTEP" + f for f in whole.split("ITEM: TIMESTEP")[1:]]
    assert len(frames) == 21 and "".join(frames) == whole
    return frames


def test_a_full_disk_keeps_whole_frames_and_the_script_line(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, frames: list[str]) -> None:
    """The disk fills in the middle of the 6th frame: the run stops with the script line,
    the step and the dump file named; the file holds exactly the first 5 frames."""
    full = tmp_path
    five = sum(len(f) for f in frames[:5])
    script = _script(full, run=20, dt="1e-05", dumps=True)
    monkeypatch.setattr(epsd3.liggghts.dump, "open", _open_on_full_disk(five + 100), raising=False)
    with pytest.raises(ParseError) as info:
        run_script(script, log=io.StringIO())
    text = str(info.value)
    assert text.startswith(f"{script}:"), text  # the run line, not a bare [Errno 28]
    assert f"cannot write dump file {full / 'dump.traj'} at step 5" in text
    assert "No space left on device" in text and "complete frames only" in text
    assert (full / "dump.traj").read_text() == "".join(frames[:5])


def test_an_interrupted_write_keeps_whole_frames(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                 frames: list[str]) -> None:
    """Ctrl-C between two partial writes of the 8th frame: it propagates as it came, and
    the file holds the first 7 frames."""
    seven = sum(len(f) for f in frames[:7])
    script = _script(tmp_path, run=20, dt="1e-05", dumps=True)
    monkeypatch.setattr(epsd3.liggghts.dump, "open",
                        _open_on_full_disk(seven + 10, KeyboardInterrupt()), raising=False)
    with pytest.raises(KeyboardInterrupt):
        run_script(script, log=io.StringIO())
    assert (tmp_path / "dump.traj").read_text() == "".join(frames[:7])


# ----------------------------------------------------------------------------- setup
def test_setup_refuses_a_nan_position_naming_the_particle() -> None:
    """Built valid, then changed: a NaN position has no contact and ran on silently."""
    sim = rolling_sphere()
    sim.particles.x[2, 0] = np.nan
    with pytest.raises(InputError, match=r"`x` holds NaN or inf at particle index 0"):
        sim.run(10)


def test_setup_refuses_a_nan_history() -> None:
    sim = bed()
    sim.run(300)
    wall = sim.walls[0]
    touching = sim.wall_contacts()[0]["i"]
    sim.wall_history[id(wall)][0, touching[0]] = np.inf
    with pytest.raises(InputError, match=rf"`wall_history` of wall 0 .* particle {touching[0]}"):
        sim.run(1)


# ----------------------------------------------------------------------------- checkpoints
@pytest.fixture(scope="module")
def saved(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, np.ndarray]]:
    """A checkpoint of the bed after 300 steps (contacts, wall contacts), and its arrays."""
    sim = bed()
    sim.run(300)
    assert sim.pairs.i.size and sim.n_contacts
    path = tmp_path_factory.mktemp("ck") / "state.npz"
    save_checkpoint(sim, path)
    return path, state_arrays(sim, copy=True)


def _changed(state: dict[str, np.ndarray], name: str, value: object) -> dict[str, np.ndarray]:
    out = dict(state)
    if value is None:
        del out[name]
    else:
        out[name] = value
    return out


def _nan_at(a: np.ndarray, index: tuple[int, ...], value: float = np.nan) -> np.ndarray:
    b = a.copy()
    b[index] = value
    return b


#: (case, how the arrays are changed, the array the error must name)
CONTENT_CASES: list[tuple[str, Callable[[dict], dict], str]] = [
    ("NaN position", lambda s: _changed(s, "particles.x",
                                        _nan_at(s["particles.x"], (1, 4))), "particles.x"),
    ("inf velocity", lambda s: _changed(s, "particles.v", _nan_at(s["particles.v"], (0, 2),
                                                                  np.inf)), "particles.v"),
    ("zero mass", lambda s: _changed(s, "particles.mass",
                                     _nan_at(s["particles.mass"], (3,), 0.0)), "particles.mass"),
    ("negative radius", lambda s: _changed(s, "particles.radius",
                                           -s["particles.radius"]), "particles.radius"),
    ("a scalar for every coordinate", lambda s: _changed(s, "particles.x", np.array(0.5)),
     "particles.x"),
    ("positions as float32", lambda s: _changed(s, "particles.x",
                                                s["particles.x"].astype(np.float32)),
     "particles.x"),
    ("transposed positions", lambda s: _changed(s, "particles.x", s["particles.x"].T.copy()),
     "particles.x"),
    ("types as floats", lambda s: _changed(s, "particles.type",
                                           s["particles.type"].astype(float)), "particles.type"),
    ("type 3 of 2", lambda s: _changed(s, "particles.type",
                                       _nan_at(s["particles.type"], (0,), 3)), "particles.type"),
    ("an id twice", lambda s: _changed(s, "particles.id",
                                       _nan_at(s["particles.id"], (5,), 1)), "particles.id"),
    ("a pair index out of range", lambda s: _changed(s, "pairs.j", s["pairs.j"] + 1000),
     "pairs.j"),
    ("pairs out of order", lambda s: _changed(s, "pairs.i", s["pairs.i"][::-1].copy()) | {
        "pairs.j": s["pairs.j"][::-1].copy()}, "pairs.i"),
    ("NaN history", lambda s: _changed(s, "pairs.history",
                                       _nan_at(s["pairs.history"], (0, 0))), "pairs.history"),
    ("NaN build positions", lambda s: _changed(s, "pairs.x_build",
                                               _nan_at(s["pairs.x_build"], (2, 7))),
     "pairs.x_build"),
    ("inf wall history", lambda s: _changed(s, "wall.0", _nan_at(s["wall.0"], (1, 0), np.inf)),
     "wall.0"),
    ("wall list as ints", lambda s: _changed(s, "wall_near.0",
                                             s["wall_near.0"].astype(np.int64)),
     "wall_near.0"),
    ("negative step", lambda s: _changed(s, "counters", s["counters"] * -1), "counters"),
    ("no build positions", lambda s: _changed(s, "pairs.x_build", None), "pairs.x_build"),
    ("an unknown array", lambda s: _changed(s, "extra", np.zeros(3)), "extra"),
    ("a pickled object array", lambda s: _changed(s, "particles.id",
                                                  np.array([object()] * 27)), "particles.id"),
]


@pytest.mark.parametrize(("case", "change", "field"), CONTENT_CASES,
                         ids=[c[0] for c in CONTENT_CASES])
def test_invalid_contents_are_refused_naming_file_and_array(
        case: str, change: Callable[[dict], dict], field: str, tmp_path: Path,
        saved: tuple[Path, dict[str, np.ndarray]]) -> None:
    path = tmp_path / "bad.npz"
    np.savez(path, **change(saved[1]))
    sim = bed()
    before = state_arrays(sim, copy=True)
    with pytest.raises(CheckpointError) as info:
        load_checkpoint(sim, path)
    text = str(info.value)
    assert f"checkpoint {str(path)!r}" in text and f"`{field}`" in text, text
    for key, value in before.items():  # nothing was loaded
        assert np.array_equal(state_arrays(sim)[key], value), key


def _truncate(path: Path, data: bytes) -> None:
    path.write_bytes(data[: len(data) // 2])


def _flip_a_data_byte(path: Path, data: bytes) -> None:
    b = bytearray(data)
    b[len(b) // 3] ^= 0xFF
    path.write_bytes(bytes(b))


def _big_header(path: Path, data: bytes) -> None:
    """A header that claims 1e12 particles: refused before anything is allocated."""
    with zipfile.ZipFile(io.BytesIO(data)) as src, zipfile.ZipFile(path, "w") as dst:
        for info in src.infolist():
            blob = src.read(info)
            if info.filename == "particles.x.npy":
                blob = blob.replace(b"(3, 27)", b"(3, 1000000000000)")
            dst.writestr(info.filename, blob)


def _npy(a: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, a)
    return buf.getvalue()


def _meta(value: str) -> Callable[[Path, bytes], None]:
    def write(path: Path, data: bytes) -> None:
        with zipfile.ZipFile(io.BytesIO(data)) as src, zipfile.ZipFile(path, "w") as dst:
            for info in src.infolist():
                blob = src.read(info)
                if info.filename == "meta.npy":
                    blob = _npy(np.array(value))
                dst.writestr(info.filename, blob)
    return write


#: (case, how the file is damaged, a part of the message)
FILE_CASES: list[tuple[str, Callable[[Path, bytes], None], str]] = [
    ("empty", lambda p, d: p.write_bytes(b""), "cannot be read"),
    ("truncated", _truncate, "cannot be read"),
    ("a flipped byte", _flip_a_data_byte, "cannot be read"),
    ("random bytes", lambda p, d: p.write_bytes(bytes(range(256)) * 8), "cannot be read"),
    ("one .npy array", lambda p, d: p.write_bytes(_npy(np.zeros(3))), "cannot be read"),
    ("a header of 1e12 particles", _big_header, "`particles.x`"),
    ("meta not JSON", _meta("{oops"), "is not an epsd3 checkpoint"),
    ("meta a JSON list", _meta("[1, 2]"), "is not an epsd3 checkpoint"),
    ("another format", _meta('{"format": "x", "fingerprint": {}}'), "unknown checkpoint format"),
]


@pytest.mark.parametrize(("case", "damage", "part"), FILE_CASES, ids=[c[0] for c in FILE_CASES])
def test_damaged_files_raise_one_named_error(case: str, damage: Callable[[Path, bytes], None],
                                             part: str, tmp_path: Path,
                                             saved: tuple[Path, dict[str, np.ndarray]]) -> None:
    """Raw BadZipFile, EOFError, KeyError, AttributeError and "pickled data" before."""
    path = tmp_path / "bad.npz"
    damage(path, saved[0].read_bytes())
    with pytest.raises(CheckpointError, match=re.escape(part)) as info:
        load_checkpoint(bed(), path)
    assert f"checkpoint {str(path)!r}" in str(info.value)


def test_a_missing_file_is_a_checkpoint_error(tmp_path: Path) -> None:
    with pytest.raises(CheckpointError, match="No such file"):
        load_checkpoint(bed(), tmp_path / "nowhere.npz")


def test_the_valid_checkpoint_still_loads(saved: tuple[Path, dict[str, np.ndarray]],
                                          tmp_path: Path) -> None:
    copy = tmp_path / "copy.npz"
    shutil.copy(saved[0], copy)
    sim = bed()
    load_checkpoint(sim, copy)
    for key, value in saved[1].items():
        if key != "meta":
            assert np.array_equal(state_arrays(sim)[key], value), key
