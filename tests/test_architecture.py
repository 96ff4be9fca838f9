"""The architecture holds: layers import downward, kernels load alone, and the slots are open.

- ``lint-imports`` keeps the layers contract of ``pyproject.toml`` (imports inside functions
  and under ``TYPE_CHECKING`` count);
- importing a kernel module loads no module of the material, stepper, script or analysis
  layers;
- a rolling law and a wall defined here, outside the package, run through ``Simulation`` by
  one ``register`` call and one ``fixes`` entry, without any edit of the package;
- ``docs/architecture.md`` shows the import graph the code has.
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest

from epsd3.dem.fixes import Gravity, Hook
from epsd3.dem.model import ContactModel
from epsd3.dem.particles import Particles
from epsd3.dem.simulation import Simulation
from epsd3.errors import InputError
from epsd3.laws import registry
from epsd3.laws.base import Requirement, RollingLaw
from epsd3.material.properties import PropertyRegistry

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import import_graph  # noqa: E402


# ---------------------------------------------------------------------- layers
def test_layers_contract_is_kept() -> None:
    exe = shutil.which("lint-imports")
    assert exe is not None, 'lint-imports is missing: pip install ".[test]" (import-linter)'
    done = subprocess.run([exe], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    assert "Layers import only downward KEPT" in done.stdout


def test_the_contract_names_every_layer_and_foundation() -> None:
    """Each package and module under epsd3 is in exactly one layer (``exhaustive``)."""
    import tomllib

    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    (contract,) = config["contracts"]
    assert contract["type"] == "layers" and contract["exhaustive"] is True
    named = {n.strip() for layer in contract["layers"] for n in layer.split("|")}
    # "(name)": an optional layer, which may not exist yet
    optional = {n[1:-1] for n in named if n.startswith("(")}
    present = {p.stem for p in (ROOT / "src" / "epsd3").iterdir()
               if (p.suffix == ".py" or (p / "__init__.py").exists())
               and p.stem not in ("__init__", "__main__")}
    assert present - optional == named - {f"({n})" for n in optional}


@pytest.mark.parametrize("module", ["epsd3.laws.rolling", "epsd3.laws.normal",
                                    "epsd3.laws.tangential", "epsd3.laws.registry"])
def test_a_kernel_loads_no_upper_layer(module: str) -> None:
    code = (f"import sys, {module}; "
            "print(' '.join(sorted(m for m in sys.modules if m.startswith('epsd3'))))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, check=True)
    loaded = done.stdout.split()
    assert module in loaded
    upper = [m for m in loaded if m.split(".")[1:2] in (["material"], ["dem"], ["liggghts"],
                                                         ["analysis"], ["cli"], ["lexer"])]
    assert not upper, f"import {module} loaded {upper}"


def test_import_epsd3_loads_nothing_until_a_name_is_used() -> None:
    code = ("import sys, epsd3; a = sorted(m for m in sys.modules if m.startswith('epsd3')); "
            "epsd3.Simulation; b = 'epsd3.liggghts.script' in sys.modules; print(a, b)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, check=True)
    assert done.stdout.strip() == "['epsd3'] False"


def test_only_the_testing_layers_import_hypothesis_and_pytest() -> None:
    """They are dependencies of epsd3 for epsd3.testing.strategies and epsd3.conformance
    only: ``import epsd3``, a kernel call and the stepper load neither, the strategies and
    the plugin do."""
    code = ("import sys, numpy as np, epsd3; epsd3.epsd3(np.zeros((3, 1)), [[0], [0], [1]], "
            "np.zeros((3, 1)), 1.0, 1.0, 0.01, 1e-6, 0.1, 0.3, k_fac=2.25, dt=1e-5); "
            "epsd3.Simulation; import epsd3.laws.registry, epsd3.testing; "
            "a = sorted(m for m in ('hypothesis', 'pytest', '_pytest') if m in sys.modules); "
            "import epsd3.testing.strategies, epsd3.conformance.plugin; "
            "print(a, 'hypothesis' in sys.modules and 'pytest' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, check=True)
    assert done.stdout.strip() == "[] True"


HEAVY = ("scipy", "trimesh")


@pytest.mark.parametrize(("deck", "expected"), [
    ("in.scale_1", []),  # one sphere on a plane: no neighbor pairs, no mesh
    ("in.scale_pile", ["scipy"]),  # pairs: the k-d tree of the neighbor build, no mesh
])
def test_epsd3_run_imports_only_what_its_deck_uses(deck: str, expected: list[str],
                                                   tmp_path: Path) -> None:
    """SciPy and trimesh are imported on first use: together 0.9 s of ``epsd3 run``'s
    start-up (1.26-1.30 s against 0.37-0.41 s for a deck of zero steps, LIGGGHTS 0.37 s)."""
    for file in (ROOT / "benchmarks" / "scaling").iterdir():
        shutil.copy(file, tmp_path)
    text = (tmp_path / deck).read_text()
    (tmp_path / deck).write_text(re.sub(r"^run \d+", "run 10", text, flags=re.M))
    code = ("import sys; from epsd3.cli import main; main(['run', sys.argv[1]]); "
            f"print(sorted({{m.split('.')[0] for m in sys.modules}} & {set(HEAVY)!r}))")
    done = subprocess.run([sys.executable, "-c", code, deck], capture_output=True, text=True,
                          timeout=120, check=True, cwd=tmp_path)
    assert done.stdout.strip().splitlines()[-1] == str(expected)


def test_committed_import_graph_is_the_codes() -> None:
    page = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    assert import_graph.block() in page, "run: python tools/import_graph.py --write"


# ---------------------------------------------------------------------- open slots
class RollingSpring(RollingLaw):
    """A toy rolling law: an uncapped spring on the accumulated relative rotation.

    ``theta += w dt`` (history, 3 doubles), ``M = k theta`` with ``k`` from its own
    per-type-pair property ``rollingSpringStiffness`` (N m/rad).
    """

    keyword: ClassVar[str] = "test_spring"
    requires: ClassVar[tuple[Requirement, ...]] = (
        Requirement("rollingSpringStiffness", "peratomtypepair", "rolling_model test_spring"),)
    table_names: ClassVar[tuple[str, ...]] = ("k_spring",)
    history_width: ClassVar[int] = 3

    @classmethod
    def tables(cls, source):
        return {"k_spring": source.pair_table("rollingSpringStiffness")}

    def torque(self, c, normal, per_pair, tables, options, hist, *, dt, update_history):
        theta = hist + c.w * dt
        if update_history:
            hist[...] = theta
        return per_pair("k_spring") * theta, np.zeros(c.w.shape[1], dtype=bool)

    def stiffness(self, normal, r_eff, i_r, per_pair, tables):
        return per_pair("k_spring"), np.zeros_like(r_eff)


@dataclass(frozen=True)
class Bowl:
    """A toy wall: the inside of a sphere of radius ``radius`` (m) around ``centre``."""

    hook: ClassVar[Hook] = "wall"
    centre: tuple[float, float, float]
    radius: float
    material_type: int = 1
    shear: None = None

    def _out(self, x: np.ndarray) -> np.ndarray:
        return x - np.asarray(self.centre)[:, None]

    def gap(self, x: np.ndarray, radius: np.ndarray) -> np.ndarray:
        return self.radius - np.sqrt((self._out(x) ** 2).sum(axis=0)) - radius

    def centre_offset(self, x: np.ndarray, idx: np.ndarray) -> np.ndarray:
        d = self._out(x[:, idx])
        dist = np.sqrt((d * d).sum(axis=0))
        return d * (1.0 - self.radius / dist)  # from the contact point, inward

    def surface_velocity(self, x: np.ndarray, idx: np.ndarray) -> np.ndarray:
        return np.zeros((3, idx.size))


@pytest.fixture
def spring_law(monkeypatch: pytest.MonkeyPatch) -> type[RollingSpring]:
    monkeypatch.setitem(registry.SUB_MODELS, ("rolling", "test_spring"), RollingSpring)
    return RollingSpring


def _bowl_scene(k: float, omega0: float, dt: float) -> Simulation:
    """A 1 cm glass-like sphere resting at the bottom of a 1 m bowl, spinning about x."""
    r = 0.01
    p = Particles.spheres([[0.0], [0.0], [-(1.0 - r) + 1e-7]], r, density=2500.0,
                          omega=[[omega0], [0.0], [0.0]])
    reg = PropertyRegistry(1)
    reg.set("youngsModulus", "peratomtype", [5e6])
    reg.set("poissonsRatio", "peratomtype", [0.3])
    reg.set("coefficientRestitution", "peratomtypepair", [[0.5]])
    reg.set("rollingSpringStiffness", "peratomtypepair", [[k]])
    model = ContactModel("hertz", tangential=None, rolling="test_spring")
    return Simulation(p, reg, model, dt=dt,
                      fixes=[Gravity((0.0, 0.0, -9.81)), Bowl((0.0, 0.0, 0.0), 1.0)])


def test_a_law_and_a_wall_from_outside_run_through_simulation(spring_law: type) -> None:
    """A sphere at the bottom of the bowl, spun about x: only the toy spring acts on the spin.

    Without a tangential model the spring torque ``k theta`` is the only torque, so the spin
    is a harmonic oscillator ``omega = omega0 cos(W t)`` with ``W = sqrt(k f / I)``, ``I =
    0.4 m R^2`` and ``f = c_r / r`` the wall factor of the rolling rotation (spec 2.3),
    ``1 + O(delta / R) = 1 + O(1e-5)`` here. The step's phase error is ``O((W dt)^2)``, 4e-5
    at 1000 steps a period (a step the normal mode allows): the first zero of the spin is at
    ``pi / (2 W)`` to 1 %.
    """
    k, omega0 = 1e-4, 2.0
    sim = _bowl_scene(k, omega0, dt=1.0)  # dt is set below from W
    mass, r = sim.particles.mass[0], sim.particles.radius[0]
    big_w = math.sqrt(k / (0.4 * mass * r * r))
    sim = _bowl_scene(k, omega0, dt=2.0 * math.pi / big_w / 1000)
    assert sim.model.history_width == 3 and sim.model.rolling_slice == slice(0, 3)
    traj = sim.run(300, guard=False)
    spin = traj.omega[:, 0, 0]
    assert np.all(np.diff(spin) < 0)  # the spring winds up: the spin falls every step
    first_zero = np.flatnonzero(spin <= 0.0)[0]
    t_zero = traj.t[first_zero - 1] + (traj.t[first_zero] - traj.t[first_zero - 1]) * (
        spin[first_zero - 1] / (spin[first_zero - 1] - spin[first_zero]))
    assert t_zero == pytest.approx(math.pi / (2.0 * big_w), rel=0.01)
    (contact,) = sim.wall_contacts()
    assert contact["i"].tolist() == [0]  # the bowl holds the sphere
    assert np.all(contact["history"][1:] == 0.0) and contact["history"][0, 0] > 0


def test_an_unregistered_keyword_names_the_registered_ones() -> None:
    with pytest.raises(InputError,
                       match=r"`rolling` must be one of \('epsd3', 'epsd', 'epsd2', 'cdt'\)"):
        ContactModel(rolling="test_spring")


def test_register_refuses_a_taken_keyword_and_a_class_that_is_no_sub_model(
        spring_law: type) -> None:
    class Other(RollingSpring):
        pass

    with pytest.raises(InputError, match="taken by RollingSpring"):
        registry.register(Other)
    with pytest.raises(InputError, match="SubModel subclass"):
        registry.register(Bowl)  # type: ignore[arg-type]
    assert registry.register(RollingSpring) is RollingSpring  # its own row again: fine


def test_history_offsets_are_summed_over_the_slots(spring_law: type) -> None:
    model = ContactModel("hooke", tangential="history", rolling="test_spring")
    assert model.keywords == ("hooke", "history", "test_spring")
    assert model.history_width == 6
    assert model.history_rows(model.tangential_law) == slice(0, 3)
    assert model.rolling_slice == slice(3, 6)
