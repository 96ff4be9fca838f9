"""The LIGGGHTS 3.8.0 command catalogue and argument validators (``epsd3.liggghts.grammar``).

Every case is one command placed after a small base deck (so that no state error masks the
syntax) with the verdict ``check_syntax`` must give: ``"ok"`` (True: LIGGGHTS accepts the
words for certain), ``"refuse"`` (LiggghtsRefusal) or ``"open"`` (False: a real command whose
words are not modelled). The verdicts of the real binary are stored in
``tests/data/grammar_verdicts.json`` (``python tests/test_grammar.py --regenerate``), so the
offline tests compare with recorded LIGGGHTS truth and the live ones (marker ``liggghts``)
with the binary itself.
"""

from __future__ import annotations

import functools
import json
import re
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from epsd3.errors import LiggghtsRefusal
from epsd3.lexer import Command, parse_script
from epsd3.liggghts.grammar import COMMANDS, STATE, STYLES, check_syntax, seed_words
from epsd3.liggghts.grammar import HANDLERS as _HANDLERS

LIGGGHTS = shutil.which("liggghts")
VERDICTS = Path(__file__).parent / "data" / "grammar_verdicts.json"
#: error->one aborts MPI before the screen buffer is flushed; unbuffered output keeps its text
UNBUFFERED = ["stdbuf", "-o0", "-e0"] if shutil.which("stdbuf") else []

#: Base decks a case is appended to. "empty" for commands that must come before the box,
#: "region" has a region but no box, "full" a box, materials, pair style, one atom and one of
#: each kind of ID (fix f1, compute c1, dump d1, group g1, variable v1, region box).
STAGES = {
    "empty": "",
    "region": """\
units si
atom_style granular
region box block -1 1 -1 1 -1 1 units box
""",
    "full": """\
units si
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
region box block -1 1 -1 1 -1 1 units box
create_box 2 box
neighbor 0.002 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5e6 5e6
fix m2 all property/global poissonsRatio peratomtype 0.45 0.45
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.9 0.9 0.9 0.9
fix m4 all property/global coefficientFriction peratomtypepair 2 0.05 0.05 0.05 0.05
pair_style gran model hertz tangential history
pair_coeff * *
timestep 1e-5
fix f1 all nve/sphere
compute c1 all ke
dump d1 all custom 100 d1.dump id x
variable v1 equal 1.0
group g1 type 1
create_atoms 1 single 0 0 0 units box
set group all density 2500 diameter 0.01
""",
}

STAGES["insert"] = STAGES["full"] + """\
fix t1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius constant 0.005
fix t2 all particletemplate/sphere 49979687 atom_type 1 density constant 2500 radius constant 0.004
fix d1 all particledistribution/discrete 67867967 2 t1 0.5 t2 0.5
"""

#: Files the cases may name, written into the run folder.
FILES = {
    "tri.stl": """\
solid t
facet normal 0 0 1
outer loop
vertex -0.5 -0.5 -0.5
vertex 0.5 -0.5 -0.5
vertex 0 0.5 -0.5
endloop
endfacet
endsolid t
""",
    "inc.in": "print hello\n",
    "one.data": """\
LIGGGHTS data file

1 atoms
1 atom types

-1 1 xlo xhi
-1 1 ylo yhi
-1 1 zlo zhi

Atoms

1 1 0.01 2500 0 0 0
""",
}

#: (stage, command line, expected verdict).
CASES: list[tuple[str, str, str]] = [
    # unknown words
    ("full", "foo 1 2", "refuse"),
    ("full", "fixx f2 all nve", "refuse"),
    ("full", "fix f2 all nve/spheer", "refuse"),
    ("full", "fix f2 all", "refuse"),
    ("full", "fix f2 all poems", "refuse"),  # in the source, not in the binary
    ("full", "compute c2 all kee", "refuse"),
    ("full", "compute c2 all", "refuse"),
    ("full", "compute c2 all voronoi/atom", "refuse"),
    ("full", "dump d2 all atom 10 d2.dump", "refuse"),  # no dump atom in LIGGGHTS 3.8.0
    ("full", "dump d2 all custom 0 d2.dump id", "refuse"),
    ("full", "dump d2 all custom 10 d2.dump", "refuse"),
    ("full", "dump d2 all custom 10 d2.dump id type x y z vx fx ix xs xu", "ok"),
    ("full", "dump d2 all custom 10 d2.dump id radius omegax", "open"),
    ("full", "dump d2 all custom 10 d2.dump id radius omegax tqz density diameter", "open"),
    ("full", "compute c2 all property/atom radius diameter", "open"),
    ("full", "dump d2 all custom 10 d2.dump id q", "open"),
    ("full", "dump d2 all custom 10 d2.dump id xx", "refuse"),
    ("full", "dump d2 all custom 10 d2.dump id x c_c1", "open"),
    ("full", "dump d2 all custom 10", "refuse"),
    ("full", "dump d2 all custom -5 d2.dump id", "refuse"),
    ("full", "dump d2 all local 10 d2.dump", "refuse"),
    ("full", "dump d2 all local 10 d2.dump index", "refuse"),
    ("full", "dump d2 all local 10 d2.dump index x", "refuse"),
    ("full", "dump d2 all custom/vtk 10 d2.vtk", "refuse"),
    ("full", "dump d2 all custom/vtk 10 d2.vtk id x", "ok"),
    ("full", "dump d2 all custom/vtk 10 d2.vtu particle_properties id vx vy vz", "ok"),
    ("full", "dump d2 all custom/vtk 10 d2.pvtp id", "ok"),
    ("full", "dump d2 all custom/vtk 10 d2.vtk id c_foo", "open"),
    ("full", "dump d2 all custom/vtk 10 d2.vtx id", "refuse"),
    ("full", "dump d2 all custom/vtk 10 d2.vt id", "refuse"),
    ("full", "dump d2 all custom/vtk 10 d2 id", "refuse"),
    ("full", "dump d2 all atom/vtk 10 d2.vtk", "ok"),
    ("full", "write_dump all custom w.dump id x", "ok"),
    ("full", "write_dump all custom w.dump id x modify sort id", "ok"),
    ("full", "write_dump all custom w.dump id x modify frobnicate 1", "open"),
    ("full", "write_dump all custom w.dump id bogus", "refuse"),
    ("full", "write_dump all xyzzy w.dump", "refuse"),
    ("full", "write_dump all", "refuse"),
    ("full", "dump d2 all atom/vtk 10 d2.vtk id", "refuse"),
    ("full", "dump d2 all mesh/stl 10 d2.stl", "ok"),
    ("full", "dump d2 all mesh/stl 10 d2.stl region", "refuse"),
    ("full", "dump d2 all stl 10 d2.stl binary local", "ok"),
    ("full", "dump d2 all mesh/stl 10 d2.stl cad", "open"),
    ("full", "dump d3 all mesh/vtk 10 d3.vtk output face cad vel", "open"),
    ("full", "dump d3 all mesh/gran/VTK 10 d3.vtk cad", "open"),
    ("full", "dump d2 all custom x d2.dump id", "refuse"),
    ("full", "region r2 none", "refuse"),
    ("full", "region r2", "refuse"),
    ("full", "region box delete", "ok"),
    ("full", "region box delete x", "refuse"),
    ("empty", "atom_style bond", "refuse"),  # in the source, not in the binary
    ("empty", "atom_style", "refuse"),
    ("empty", "atom_style granular", "ok"),
    ("empty", "atom_style sphere 1", "refuse"),
    ("empty", "atom_style granulr", "refuse"),
    ("empty", "atom_style hybrid granular molecular", "open"),
    ("empty", "pair_style none", "ok"),
    ("empty", "pair_style lj/cut 2.5", "refuse"),
    ("empty", "pair_style", "refuse"),
    # input control
    ("full", "clear", "ok"),
    ("full", "clear x", "refuse"),
    ("full", "quit", "ok"),
    ("full", "quit 0", "refuse"),
    ("full", "echo both", "ok"),
    ("full", "echo", "refuse"),
    ("full", "echo both x", "refuse"),
    ("full", "echo bothh", "refuse"),
    ("full", "include inc.in", "ok"),
    ("full", "include", "refuse"),
    ("full", "include inc.in x", "refuse"),
    ("full", "label here", "ok"),
    ("full", "label", "refuse"),
    ("full", "label a b", "refuse"),
    ("full", "jump inc.in", "ok"),
    ("full", "jump", "refuse"),
    ("full", "jump inc.in here x", "refuse"),
    ("full", "log log.x append", "ok"),
    ("full", "log log.x", "ok"),
    ("full", "log log.x appendd", "refuse"),
    ("full", "log log.x append x", "refuse"),
    ("full", "thermo_log t.log", "ok"),
    ("full", "thermo_log t.log appnd", "refuse"),
    ("full", "next", "refuse"),
    ("full", "print 'hello world' screen no", "ok"),
    ("full", "print", "refuse"),
    ("full", "print hi screen", "refuse"),
    ("full", "print hi screen maybe", "refuse"),
    ("full", "print hi scren yes", "refuse"),
    ("full", "print hi file p.txt newline no", "ok"),
    ("full", "print hi extra", "refuse"),
    ("full", "shell mkdir sub", "ok"),
    ("full", "shell", "refuse"),
    ("full", "shell cd", "refuse"),
    ("full", "shell mv a", "refuse"),
    ("full", "shell mv a b c", "refuse"),
    ("full", "shell true", "ok"),
    ("full", "if 1 then 'print hi'", "open"),
    ("full", "if 1 then", "refuse"),
    ("full", "partition yes 1 print hi", "open"),
    ("full", "partition maybe 1 print hi", "refuse"),
    ("full", "partition yes 2 print hi", "refuse"),
    ("full", "partition yes 1", "refuse"),
    ("full", "variable v2 equal 2", "ok"),
    # settings
    ("empty", "units si", "ok"),
    ("empty", "units", "refuse"),
    ("empty", "units si cgs", "refuse"),
    ("empty", "units SI", "refuse"),
    ("empty", "dimension 2", "ok"),
    ("empty", "dimension", "refuse"),
    ("empty", "dimension 3 2", "refuse"),
    ("empty", "dimension two", "refuse"),
    ("empty", "dimension 4", "refuse"),
    ("empty", "dimension 3.0", "refuse"),
    ("full", "newton off", "ok"),
    ("full", "newton off off", "ok"),
    ("full", "newton", "refuse"),
    ("full", "newton off off off", "refuse"),
    ("full", "newton of", "refuse"),
    ("full", "modify_timing verbose", "ok"),
    ("full", "modify_timing", "refuse"),
    ("full", "modify_timing on x", "refuse"),
    ("full", "soft_particles yes", "ok"),
    ("full", "soft_particles", "refuse"),
    ("full", "soft_particles yes no", "refuse"),
    ("full", "hard_particles maybe", "refuse"),
    ("full", "write_restart_on_signal no", "ok"),
    ("full", "timestep 1e-6", "ok"),
    ("full", "timestep", "refuse"),
    ("full", "timestep 1e-6 1", "refuse"),
    ("full", "timestep 1e-6s", "refuse"),
    ("full", "timestep 0.5.3", "ok"),
    ("full", "mass 1 1.0", "open"),  # refused for the granular stage, see test_mass
    ("full", "mass 1", "refuse"),
    ("full", "mass 1 1.0 2", "refuse"),
    ("full", "dielectric 2", "ok"),
    ("full", "dielectric x", "refuse"),
    ("full", "suffix off", "ok"),
    ("full", "suffix", "refuse"),
    ("full", "reset_timestep 100", "ok"),
    ("full", "reset_timestep", "refuse"),
    ("full", "reset_timestep 100 1", "refuse"),
    ("full", "reset_timestep -5", "refuse"),
    ("full", "reset_timestep x", "ok"),  # read with atoll: 0
    ("full", "unfix f1", "ok"),
    ("full", "unfix", "refuse"),
    ("full", "unfix f1 f1", "refuse"),
    ("full", "uncompute c1", "ok"),
    ("full", "uncompute c1 x", "refuse"),
    ("full", "undump d1", "ok"),
    ("full", "undump", "refuse"),
    ("empty", "boundary p p f", "ok"),
    ("empty", "boundary fs fm p", "ok"),
    ("empty", "boundary p p", "refuse"),
    ("empty", "boundary p p f f", "refuse"),
    ("empty", "boundary p p x", "refuse"),
    ("empty", "boundary pf p p", "refuse"),
    ("full", "communicate single vel yes", "ok"),
    ("full", "communicate multi cutoff 0.1", "ok"),
    ("full", "communicate", "refuse"),
    ("full", "communicate single vel", "refuse"),
    ("full", "communicate single vel yes x", "refuse"),
    ("full", "communicate single cutoff x", "refuse"),
    ("full", "communicate single cutoff -1", "refuse"),
    ("full", "communicate single vell yes", "refuse"),
    ("full", "communicate double", "refuse"),
    ("empty", "processors * * *", "ok"),
    ("empty", "processors 1 1 1 map xyz", "ok"),
    ("empty", "processors 1 1 1 grid numa", "ok"),
    ("empty", "processors 1 1", "refuse"),
    ("empty", "processors 2 1 1", "refuse"),
    ("empty", "processors 1 1 x", "refuse"),
    ("empty", "processors 1 1 -1", "refuse"),
    ("empty", "processors 1 1 1 map", "refuse"),
    ("empty", "processors 1 1 1 map abc", "refuse"),
    ("empty", "processors 1 1 1 mapp xyz", "refuse"),
    ("empty", "processors 1 1 1 part 1 2 multiple", "refuse"),
    ("empty", "processors 1 1 1 grid custom f.txt", "refuse"),
    ("empty", "processors 1 1 1 file f.txt", "ok"),
    ("empty", "atom_modify map array", "ok"),
    ("empty", "atom_modify map hash sort 0 0.0", "ok"),
    ("empty", "atom_modify", "refuse"),
    ("empty", "atom_modify map", "refuse"),
    ("empty", "atom_modify map array x", "refuse"),
    ("empty", "atom_modify map arry", "refuse"),
    ("empty", "atom_modify sort 10 x", "refuse"),
    ("empty", "atom_modify sort -1 1", "refuse"),
    ("empty", "atom_modify first g1 sort 10 1", "refuse"),
    ("full", "neighbor 0.001 bin", "ok"),
    ("full", "neighbor 0.001", "refuse"),
    ("full", "neighbor 0.001 bin 1", "refuse"),
    ("full", "neighbor 1mm bin", "refuse"),
    ("full", "neighbor -1 bin", "refuse"),
    ("full", "neighbor 0.001 binn", "refuse"),
    ("full", "neigh_modify delay 0 every 1 check yes", "ok"),
    ("full", "neigh_modify", "ok"),
    ("full", "neigh_modify delay", "refuse"),
    ("full", "neigh_modify delay 0 x", "refuse"),
    ("full", "neigh_modify delay 0.5", "refuse"),
    ("full", "neigh_modify every 0", "refuse"),
    ("full", "neigh_modify delya 0", "refuse"),
    ("full", "neigh_modify check maybe", "refuse"),
    ("full", "neigh_modify cluster yes", "refuse"),
    ("full", "neigh_modify contact_distance_factor 0.5", "refuse"),
    ("full", "neigh_modify contact_distance_factor 1.5x", "ok"),
    ("full", "neigh_modify exclude type 1 2 page 100000 one 2000 binsize 0.01", "ok"),
    ("full", "neigh_modify exclude type 1", "refuse"),
    ("full", "neigh_modify exclude types 1 2", "refuse"),
    ("full", "neigh_modify exclude none", "ok"),
    ("full", "run 10", "ok"),
    ("full", "run 10 pre no post no", "ok"),
    ("full", "run", "refuse"),
    ("full", "run 10 20", "refuse"),
    ("full", "run 10 pre", "refuse"),
    ("full", "run 10 pre maybe", "refuse"),
    ("full", "run 10 psot no", "refuse"),
    ("full", "run x", "ok"),  # atoll: 0 steps
    ("full", "run -1", "refuse"),
    ("full", "run 3000000000", "refuse"),
    ("full", "run 10 upto", "open"),
    ("full", "run 10 start -1", "refuse"),
    ("full", "run 10 start 0 stop 10", "open"),
    ("full", "run 10 every 5 NULL", "ok"),
    ("full", "run 10 every 5 \"print hi\" \"print ho\"", "ok"),
    ("full", "run 10 every 0 NULL", "refuse"),
    ("full", "run 10 pre no post yes", "ok"),
    ("full", "run 10 pre maybe", "refuse"),
    ("full", "compute t all temp", "ok"),
    ("full", "compute t all temp extra", "refuse"),
    ("full", "compute_modify thermo_temp dynamic yes", "open"),
    ("full", "compute_modify thermo_temp", "refuse"),
    ("full", "fix p all print 10 hello", "ok"),
    ("full", "fix p all print 10 \"x y\" screen no title t", "ok"),
    ("full", "fix p all print 10 x file out.txt", "open"),
    ("full", "fix p all print 0 x", "refuse"),
    ("full", "fix p all print 10", "refuse"),
    ("full", "fix p all print 10 x screen maybe", "refuse"),
    ("full", "fix p all print 10 x title", "refuse"),
    ("full", "run 10 every 0 NULL", "refuse"),
    ("full", "run 10 every 5", "refuse"),
    # regions
    ("full", "region r2 block 0 1 0 1 0 1", "ok"),
    ("full", "region r2 block 0 1 0 1 0 1 units box side out", "ok"),
    ("full", "region r2 block -1 1 INF INF EDGE EDGE units lattice", "ok"),
    ("full", "region r2 block 0 1 0 1 0", "refuse"),
    ("full", "region r2 block 0 1 0 1 0 1 1", "refuse"),
    ("full", "region r2 block 0 1 0 1 0 x", "refuse"),
    ("full", "region r2 block 1 0 0 1 0 1", "refuse"),
    ("full", "region r2 block 0 1 0 1 0 1 side", "refuse"),
    ("full", "region r2 block 0 1 0 1 0 1 side inside", "refuse"),
    ("full", "region r2 block 0 1 0 1 0 1 unit box", "refuse"),
    ("full", "region r2 block 0 1 0 1 0 1 units boxx", "refuse"),
    ("full", "region r2 block 0 1 0 1 0 1 move v_v1 NULL NULL", "ok"),
    ("full", "region r2 block 0 1 0 1 0 1 move v1 NULL NULL", "refuse"),
    ("full", "region r2 block 0 1 0 1 0 1 move v_v1 NULL", "refuse"),
    ("full", "region r2 block 0 1 0 1 0 1 rotate v_v1 0 0 0 0 0 1", "ok"),
    ("full", "region r2 block 0 1 0 1 0 1 rotate v_v1 0 0 0 0 0 0", "refuse"),
    ("full", "region r2 block 0 1 0 1 0 1 rotate v_v1 0 0 0 0 0", "refuse"),
    ("full", "region r2 block 0 1 0 1 0 1 rotate 1 0 0 0 0 0 1", "refuse"),
    ("full", "region r2 block 0 1 0 1 0 1 seed 15485863", "ok"),
    ("full", "region r2 block 0 1 0 1 0 1 seed 12345", "refuse"),
    ("full", "region r2 block 0 1 0 1 0 1 seed 5000000000", "refuse"),
    ("full", "region r2 block 0 1 0 1 0 1 volume_limit 1e-12", "ok"),
    ("full", "region r2 block EDGE 0.5 0 1 0 1", "open"),
    ("full", "region r2 prism 0 1 0 1 0 1 0.1 0 0", "ok"),
    ("full", "region r2 prism 0 1 0 1 0 1 0.1 0", "refuse"),
    ("full", "region r2 prism 0 1 0 1 0 0 0.1 0 0", "refuse"),
    ("full", "region r2 prism INF INF 0 1 0 1 0.1 0 0", "refuse"),
    ("full", "region r2 cylinder z 0 0 0.5 0 1", "ok"),
    ("full", "region r2 cylinder z 0 0 0.5 INF INF side out", "ok"),
    ("full", "region r2 cylinder z 0 0 0.5 0", "refuse"),
    ("full", "region r2 cylinder z 0 0 0.5 0 1 2", "refuse"),
    ("full", "region r2 cylinder w 0 0 0.5 0 1", "refuse"),
    ("full", "region r2 cylinder z 0 0 0 0 1", "refuse"),
    ("full", "region r2 cylinder z 0 0 r 0 1", "refuse"),
    ("full", "region r2 sphere 0 0 0 0.5", "ok"),
    ("full", "region r2 sphere 0 0 0", "refuse"),
    ("full", "region r2 sphere 0 0 0 0.5 1", "refuse"),
    ("full", "region r2 sphere 0 0 0 -0.5", "refuse"),
    ("full", "region r2 sphere 0 0 x 0.5", "refuse"),
    ("full", "region r2 plane 0 0 0 0 0 1", "ok"),
    ("full", "region r2 plane 0 0 0 0 0 0", "refuse"),
    ("full", "region r2 plane 0 0 0 0 0", "refuse"),
    ("full", "region r2 plane 0 0 0 0 0 1 side in x", "refuse"),
    ("full", "region r2 cone z 0 0 0.1 0.2 0 1", "ok"),
    # box and atoms
    ("region", "create_box 1 box", "ok"),
    ("region", "create_box 1 box extra", "ok"),  # words after the region are ignored
    ("region", "create_box 1 box bonds 1", "refuse"),
    ("region", "create_box 1.5 box", "refuse"),
    ("region", "create_box x box", "refuse"),
    ("region", "create_box", "refuse"),
    ("full", "lattice sc 0.02", "ok"),
    ("full", "lattice none 1.0", "ok"),
    ("full", "lattice none 1.0 2", "refuse"),
    ("full", "lattice none 0", "refuse"),
    ("full", "lattice sc", "refuse"),
    ("full", "lattice sc x", "refuse"),
    ("full", "lattice sq 0.02", "refuse"),
    ("full", "lattice scc 0.02", "refuse"),
    ("full", "lattice fcc 0.02 origin 0.5 0.5 0.5 orient x 1 0 0 spacing 1 1 1", "ok"),
    ("full", "lattice fcc 0.02 origin 0.5 0.5", "refuse"),
    ("full", "lattice fcc 0.02 origin 0.5 0.5 1.0", "refuse"),
    ("full", "lattice fcc 0.02 orient x 0 1 0", "refuse"),
    ("full", "lattice fcc 0.02 orient z 0 0 -1", "refuse"),
    ("full", "lattice fcc 0.02 orient x 1.0 0 0", "refuse"),
    ("full", "lattice fcc 0.02 spacing 1 0 1", "refuse"),
    ("full", "lattice fcc 0.02 basis 0 0 0", "refuse"),
    ("full", "lattice fcc 0.02 orgin 0 0 0", "refuse"),
    ("full", "lattice custom 0.02 basis 0 0 0 a1 1 0 0", "ok"),
    ("full", "lattice custom 0.02", "refuse"),
    ("full", "lattice custom 0.02 basis 0 0 0 a1 1 0 0 a2 2 0 0", "refuse"),
    ("full", "create_atoms 1 single 0.1 0 0", "ok"),
    ("full", "create_atoms 1 single 0.1 0 0 units box remap yes", "ok"),
    ("full", "create_atoms 1 single 0.1 0", "refuse"),
    ("full", "create_atoms 1 single 0.1 0 0 units", "refuse"),
    ("full", "create_atoms 1 single 0.1 0 0 units boxx", "refuse"),
    ("full", "create_atoms 1 single 0.1 0 0 x", "refuse"),
    ("full", "create_atoms 1 single 0.1 0 y", "refuse"),
    ("full", "create_atoms 0 single 0.1 0 0", "refuse"),
    ("full", "create_atoms one single 0.1 0 0", "refuse"),
    ("full", "create_atoms 1 singel 0.1 0 0", "refuse"),
    ("full", "create_atoms 1", "refuse"),
    ("full", "create_atoms 1 random 10007 12 NULL", "ok"),  # 3.8.0 seeds with the count
    ("full", "create_atoms 1 random 5 15485863 NULL", "refuse"),
    ("full", "create_atoms 1 random -10007 15485863 NULL", "refuse"),
    ("full", "create_atoms 1 random 10007 15485863", "refuse"),
    ("full", "create_atoms 1 single 0.1 0 0 all_in 0.1", "refuse"),
    ("full", "create_atoms 1 region box all_in 0", "refuse"),
    ("full", "create_atoms 1 box basis 0 1", "refuse"),
    ("region", "read_data one.data", "ok"),
    ("region", "read_data", "refuse"),
    ("region", "read_data one.data extra", "refuse"),
    ("region", "read_data one.data fix f1 NULL", "refuse"),
    # pair
    ("region", "pair_style gran model hertz tangential history", "ok"),
    ("region", "pair_style gran model hertz tangential history rolling_friction epsd3 "
               "torsionTorque on", "ok"),
    ("region", "pair_style gran", "refuse"),
    ("region", "pair_style gran model hertzz", "refuse"),
    ("region", "pair_style gran model hertz tangential history torsionTorque on", "refuse"),
    ("region", "pair_style gran model hertz tangential history limitForce maybe", "refuse"),
    ("region", "pair_style gran model hertz tangential history limitForce", "refuse"),
    ("region", "pair_style gran model hertz extra", "refuse"),
    ("region", "pair_style gran/hertz/history", "refuse"),
    ("region", "pair_style gran model hooke cohesion sjkr tangential history", "open"),
    ("region", "pair_style gran model hooke tangential history cohesion sjkr", "open"),
    ("full", "pair_coeff * *", "ok"),
    ("full", "pair_coeff 1 2", "ok"),
    ("full", "pair_coeff 1", "refuse"),
    ("full", "pair_coeff * * 1", "refuse"),
    ("full", "pair_coeff 2 1", "refuse"),
    ("full", "pair_coeff a b", "refuse"),
    ("full", "pair_coeff 0 1", "refuse"),
    # fixes
    ("full", "fix p1 all property/global kn scalar 1e5", "ok"),
    ("full", "fix p1 all property/global kn vector 1 2 3", "ok"),
    ("full", "fix p1 all property/global kn peratomtypepair 2 1 2 2 1", "ok"),
    ("full", "fix p1 all property/global kn scalar", "refuse"),
    ("full", "fix p1 all property/global kn scalar x", "refuse"),
    ("full", "fix p1 all property/global kn scalarr 1", "refuse"),
    ("full", "fix p1 all property/global kn peratomtypepair 2 1 2 3 1", "refuse"),
    ("full", "fix p1 all property/global kn peratomtypepair 2 1 2 3", "refuse"),
    ("full", "fix p1 all property/global kn peratomtypepair 3 1 2 2 1", "refuse"),
    ("full", "fix p1 all property/global kn matrix 2 1 2 3 4 5 6", "ok"),
    ("full", "fix p1 all property/global kn matrix x 1 2", "refuse"),
    ("full", "fix p1 all custom_property/global kn peratomtype 1 2", "ok"),
    ("full", "fix p1 all custom_property/global kn atomtype", "refuse"),
    ("full", "fix g1 all gravity 9.81 vector 0 0 -1", "ok"),
    ("full", "fix g1 all gravity v_v1 vector 0 0 v_v1", "ok"),
    ("full", "fix g1 all gravity 9.81 vector 0 0", "refuse"),
    ("full", "fix g1 all gravity 9.81 vector 0 0 -1 0", "refuse"),
    ("full", "fix g1 all gravity 9.81 vector 0 0 down", "refuse"),
    ("full", "fix g1 all gravity 9.81 vectr 0 0 -1", "refuse"),
    ("full", "fix g1 all gravity 9.81 chute 30", "ok"),
    ("full", "fix g1 all gravity 9.81 spherical 0 180", "ok"),
    ("full", "fix g1 all gravity 9.81", "refuse"),
    ("full", "fix n2 all nve", "ok"),
    ("full", "fix n2 all nve extra", "ok"),  # FixNVE ignores further words
    ("full", "fix f1 all nve/sphere", "ok"),
    ("full", "fix f1 all nve/sphere update", "refuse"),
    ("full", "fix f1 all nve/sphere extra", "refuse"),
    ("full", "fix f1 all nve/sphere update dipol", "refuse"),
    ("full", "fix f1 all nve/sphere update dipole", "open"),
    ("full", "fix e2 all enforce2d", "ok"),
    ("full", "fix e2 all enforce2d x", "refuse"),
    ("full", "fix e2 all freeze", "ok"),
    ("full", "fix e2 all freeze 1", "refuse"),
    ("full", "fix v2 all viscous 0.1", "ok"),
    ("full", "fix v2 all viscous 0.1 scale 1 2", "ok"),
    ("full", "fix v2 all viscous", "refuse"),
    ("full", "fix v2 all viscous x", "refuse"),
    ("full", "fix v2 all viscous 0.1 scale 1", "refuse"),
    ("full", "fix v2 all viscous 0.1 scale 0 2", "refuse"),
    ("full", "fix v2 all viscous 0.1 scal 1 2", "refuse"),
    ("full", "fix a2 all addforce 1 0 0", "ok"),
    ("full", "fix a2 all addforce v_v1 0 0 region box energy v_v1", "ok"),
    ("full", "fix a2 all addforce 1 0", "refuse"),
    ("full", "fix a2 all addforce 1 0 x", "refuse"),
    ("full", "fix a2 all addforce 1 0 NULL", "refuse"),
    ("full", "fix a2 all addforce 1 0 0 region", "refuse"),
    ("full", "fix a2 all addforce 1 0 0 energy 5", "refuse"),
    ("full", "fix a2 all addforce 1 0 0 regoin box", "refuse"),
    ("full", "fix a2 all setforce NULL 0 0", "ok"),
    ("full", "fix a2 all setforce 0 0 0 region box", "ok"),
    ("full", "fix a2 all setforce 0 0 0 energy v_v1", "refuse"),
    ("full", "fix a2 all setforce 0 0", "refuse"),
    # output
    ("full", "thermo 100", "ok"),
    ("full", "thermo v_v1", "ok"),
    ("full", "thermo", "refuse"),
    ("full", "thermo 100 200", "refuse"),
    ("full", "thermo 1e3", "refuse"),
    ("full", "thermo -1", "refuse"),
    ("full", "thermo_style custom step atoms ke time cpu v_v1", "ok"),
    ("full", "thermo_style custom step c_c1", "open"),
    ("full", "thermo_style one", "ok"),
    ("full", "thermo_style multi x", "ok"),
    ("full", "thermo_style", "refuse"),
    ("full", "thermo_style custom", "refuse"),
    ("full", "thermo_style custom step pe", "refuse"),
    ("full", "thermo_style custom step tmep", "refuse"),
    ("full", "thermo_style costum step", "refuse"),
    ("full", "thermo_style custom step v_v1[1]", "refuse"),
    ("full", "thermo_modify lost ignore norm no flush yes line one", "ok"),
    ("full", "thermo_modify format float %g format int %8d", "ok"),
    ("full", "thermo_modify", "refuse"),
    ("full", "thermo_modify lost", "refuse"),
    ("full", "thermo_modify lost maybe", "refuse"),
    ("full", "thermo_modify norm no x", "refuse"),
    ("full", "thermo_modify temp c1", "refuse"),
    ("full", "thermo_modify format int %8i", "refuse"),
    ("full", "thermo_modify format 1 %8d", "open"),
    ("full", "thermo_modify format 0 %8d", "refuse"),
    ("full", "restart 1000 r.*", "ok"),
    ("full", "restart 1000 a b", "ok"),
    ("full", "restart 0", "ok"),
    ("full", "restart 0 r", "refuse"),
    ("full", "restart 1000", "refuse"),
    ("full", "restart 1000 a b c", "refuse"),
    ("full", "restart x r", "refuse"),
    ("full", "write_restart w.restart", "ok"),
    ("full", "write_restart w.restart region box", "ok"),
    ("full", "write_restart", "refuse"),
    ("full", "write_restart w.restart region", "refuse"),
    ("full", "write_restart w.restart regoin box", "refuse"),
    ("empty", "read_restart", "refuse"),
    ("empty", "read_restart a.restart b.restart", "refuse"),
    ("full", "write_data w.data", "ok"),
    ("full", "write_data w.data pair ij", "ok"),
    ("full", "write_data", "refuse"),
    ("full", "write_data w.data pair", "refuse"),
    ("full", "write_data w.data pair ik", "refuse"),
    ("full", "write_data w.data x", "refuse"),
    # insertion
    ("full", "fix t1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 "
             "radius constant 0.005", "ok"),
    ("full", "fix t1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500",
     "refuse"),
    ("full", "fix t1 all particletemplate/sphere 15485863 radius constant 0.005", "refuse"),
    ("full", "fix t1 all particletemplate/sphere 12345 atom_type 1 density constant 2500 "
             "radius constant 0.005", "refuse"),
    ("full", "fix t1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 "
             "radius gaussian 0.005 0.001", "refuse"),
    ("full", "fix t1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 "
             "radius constant", "refuse"),
    ("full", "fix t1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 "
             "radius constant 0.005 colour red", "refuse"),
    ("full", "fix t1 all particletemplate/sphere 15485863 atom_type 0 density constant 2500 "
             "radius constant 0.005", "refuse"),
    ("full", "fix t1 all particletemplate/sphere 15485863 atom_type 1 density constant -1 "
             "radius constant 0.005", "refuse"),
    ("full", "fix t1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 "
             "radius constant 0.005 volume_limit 0", "refuse"),
    ("full", "fix t1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 "
             "radius constant 0.005 relative maybe", "refuse"),
    ("full", "fix t1 all particletemplate/sphere", "refuse"),
    ("insert", "fix d2 all particledistribution/discrete 15485867 1 t1 1.0", "ok"),
    ("insert", "fix d2 all particledistribution/discrete 15485867 2 t1 0.5 t2 0.5", "ok"),
    ("insert", "fix d2 all particledistribution/discrete 15485867 2 t1 0.5 t1 0.5", "refuse"),
    ("insert", "fix d2 all particledistribution/discrete 15485867 1 t1", "refuse"),
    ("insert", "fix d2 all particledistribution/discrete 15485867 2 t1 1.0", "refuse"),
    ("insert", "fix d2 all particledistribution/discrete 15485867 1 t1 1.0 x", "refuse"),
    ("insert", "fix d2 all particledistribution/discrete 15485867 0 t1 1.0 x", "refuse"),
    ("insert", "fix d2 all particledistribution/discrete 15485867 1 t1 -1", "refuse"),
    ("insert", "fix d2 all particledistribution/discrete 1234 1 t1 1.0", "refuse"),
    ("insert", "fix d2 all particledistribution/discrete/numberbased 15485867 1 t1 1.0", "ok"),
    ("insert", "fix d2 all particledistribution/discrete/massbased 15485867 1 t1", "refuse"),
    ("insert", "fix i2 all insert/stream seed 32452843 distributiontemplate d1", "open"),
    ("insert", "fix i2 all insert/pack seed 32452843 distributiontemplate d1", "open"),
    ("insert", "fix i2 all insert/pack seed 32452843 distributiontemplate", "refuse"),
    ("insert", "fix i2 all insert/pack seeds 32452843 distributiontemplate d1 x y", "refuse"),
    ("insert", "fix i2 all insert/pack seed 1000 distributiontemplate d1 x y", "refuse"),
    ("insert", "fix i2 all insert/rate/region seed 123457 distributiontemplate d1 x", "open"),
    # atoms and groups
    ("full", "set group all density 2000 diameter 0.02 vx 0.1 omegaz 1 x 0 type 1", "ok"),
    ("full", "set atom 1 mass 0.001", "ok"),
    ("full", "set group all", "refuse"),
    ("full", "set group all density", "refuse"),
    ("full", "set group all density x", "refuse"),
    ("full", "set group all density 0", "refuse"),
    ("full", "set group all diameter -1", "refuse"),
    ("full", "set group all densty 2000", "refuse"),
    ("full", "set groups all density 2000", "refuse"),
    ("full", "set group all type 1.5", "refuse"),
    ("full", "set group all vx v_v1", "open"),
    ("full", "set group all image 0 0 0", "open"),
    ("full", "group g2 type 1 2", "ok"),
    ("full", "group g2 type <> 1 2", "ok"),
    ("full", "group g2 id > 0", "ok"),
    ("full", "group g2 region box", "ok"),
    ("full", "group g2 union g1 all", "ok"),
    ("full", "group g2 subtract all g1", "ok"),
    ("full", "group g1 delete", "ok"),
    ("full", "group g2", "refuse"),
    ("full", "group g2 type", "refuse"),
    ("full", "group g2 type <> 1", "refuse"),
    ("full", "group g2 type > 1 2", "refuse"),
    ("full", "group g2 type > x", "refuse"),
    ("full", "group g2 region box x", "refuse"),
    ("full", "group g2 regoin box", "refuse"),
    ("full", "group g2 subtract all", "refuse"),
    ("full", "group g2 empty", "refuse"),
    ("full", "velocity all set 0.1 0 NULL", "ok"),
    ("full", "velocity all set v_v1 0 0 sum yes units box", "ok"),
    ("full", "velocity all set 0.1 0", "refuse"),
    ("full", "velocity all set 0.1 0 x", "refuse"),
    ("full", "velocity all set 0.1 0 0 sum", "refuse"),
    ("full", "velocity all set 0.1 0 0 summ yes", "refuse"),
    ("full", "velocity all create 1.0 15485863", "refuse"),
    ("full", "velocity all zero linear", "ok"),
    ("full", "velocity all zero lineal", "refuse"),
    ("full", "velocity all", "refuse"),
    ("full", "displace_atoms all move 0.1 0 0", "ok"),
    ("full", "displace_atoms all move 0.1 0 0 units lattice", "ok"),
    ("full", "displace_atoms all move 0.1 0", "refuse"),
    ("full", "displace_atoms all move 0.1 0 x", "refuse"),
    ("full", "displace_atoms all move 0.1 0 0 units", "refuse"),
    ("full", "displace_atoms all shift 0.1 0 0", "refuse"),
    ("full", "displace_atoms all random 0.001 0.001 0 15485863 units box", "ok"),
    ("full", "displace_atoms all random 0.001 0.001 0 12345", "refuse"),
    ("full", "displace_atoms all random 0.001 0.001 0", "refuse"),
    ("full", "delete_atoms group g1", "ok"),
    ("full", "delete_atoms region box compress no", "ok"),
    ("full", "delete_atoms group", "refuse"),
    ("full", "delete_atoms group g1 compress", "refuse"),
    ("full", "delete_atoms group g1 compres no", "refuse"),
    ("full", "delete_atoms type 1", "refuse"),
    # computes
    ("full", "compute c2 all ke", "ok"),
    ("full", "compute c2 all ke halfstep", "ok"),
    ("full", "compute c2 all ke update_on_run_end yes", "ok"),
    ("full", "compute c2 all ke update_on_run_end", "refuse"),
    ("full", "compute c2 all ke update_on_run_end maybe", "refuse"),
    ("full", "compute c2 all ke halfstp", "refuse"),
    ("full", "compute c2 all ke halfstep x", "refuse"),
    ("full", "compute c2 all erotate/sphere", "ok"),
    ("full", "compute c2 all erotate/sphere x", "refuse"),
    ("full", "compute c2 all contact/atom", "ok"),
    ("full", "compute c2 all contact/atom skin 0.001", "ok"),
    ("full", "compute c2 all contact/atom skin", "refuse"),
    ("full", "compute c2 all contact/atom skn 0.001", "refuse"),
    ("full", "compute c2 all pair/gran/local pos id force history", "ok"),
    ("full", "compute c2 all pair/gran/local", "ok"),
    ("full", "compute c2 all pair/gran/local pos forces", "refuse"),
    ("full", "compute c2 all pair/gran/local extraSurfDistance", "refuse"),
    ("full", "compute c2 all wall/gran/local pos vel", "open"),
    ("full", "compute c2 all wall/gran/local pos vell", "refuse"),
    ("full", "compute c2 all property/atom id x vx fz", "ok"),
    ("full", "compute c2 all property/atom radius", "open"),
    ("full", "compute c2 all property/atom", "refuse"),
    ("full", "compute c2 all property/atom xx", "refuse"),
    ("full", "compute c2 all erotate", "open"),
    ("full", "compute c2 all reduce sum x vx fz", "ok"),
    ("full", "compute c2 all reduce max z vz replace 1 2", "ok"),
    ("full", "compute c2 all reduce sum c_c1", "open"),
    ("full", "compute c2 all reduce sum", "refuse"),
    ("full", "compute c2 all reduce total x", "refuse"),
    ("full", "compute c2 all reduce sum x xx", "refuse"),
    ("full", "compute c2 all reduce sum x z replace 1 2", "refuse"),
    ("full", "compute c2 all reduce max x z replace 1 3", "refuse"),
    ("full", "compute c2 all reduce max x z replace 1 1", "refuse"),
    # walls
    ("full", "fix w1 all wall/gran model hertz tangential history primitive type 1 zplane 0.0",
     "ok"),
    ("full", "fix w1 all wall/gran model hertz tangential history primitive type 1 zcylinder "
             "0.5 0 0", "ok"),
    ("full", "fix w1 all wall/gran model hertz tangential history primitive type 1 zplane",
     "refuse"),
    ("full", "fix w1 all wall/gran model hertz tangential history primitive type 1 zplane x",
     "refuse"),
    ("full", "fix w1 all wall/gran model hertz tangential history primitive type 1 zplan 0",
     "refuse"),
    ("full", "fix w1 all wall/gran model hertz tangential history primitive type 0 zplane 0",
     "refuse"),
    ("full", "fix w1 all wall/gran model hertz tangential history primitive type 1 zplane 0 "
             "shear x 0.1", "ok"),
    ("full", "fix w1 all wall/gran model hertz tangential history primitive type 1 zplane 0 "
             "foo on", "refuse"),
    ("full", "fix w1 all wall/gran model hertz tangential history", "refuse"),
    ("full", "fix w1 all wall/gran model hertzz tangential history primitive type 1 zplane 0",
     "refuse"),
    ("full", "dump_modify d1 every 50 first yes flush no append no pad 3", "ok"),
    ("full", "dump_modify d1 every v_v1", "ok"),
    ("full", "dump_modify d1", "refuse"),
    ("full", "dump_modify d1 every", "refuse"),
    ("full", "dump_modify d1 every 0", "refuse"),
    ("full", "dump_modify d1 every x", "refuse"),
    ("full", "dump_modify d1 first maybe", "refuse"),
    ("full", "dump_modify d1 pad -1", "refuse"),
    ("full", "dump_modify d1 sort id", "ok"),
    ("full", "dump_modify d1 sort -2 every 10", "ok"),
    ("full", "dump_modify d1 sort", "refuse"),
    ("full", "dump_modify d1 sort 0", "refuse"),
    ("full", "dump_modify d1 sort x", "refuse"),
    ("full", "dump_modify d1 format '%d %g'", "open"),
    ("full", "dump_modify d1 format", "refuse"),
    ("full", "dump_modify d1 region box", "open"),
    ("full", "fix ts all check/timestep/gran 1000 0.1 0.1", "ok"),
    ("full", "fix ts all check/timestep/gran 1000 0.1 0.1 warn no error yes vmax 2", "ok"),
    ("full", "fix ts all check/timestep/gran check_every_time 1000 0.1 0.1", "ok"),
    ("full", "fix ts all check/timestep/gran 1000 0.1", "refuse"),
    ("full", "fix ts all check/timestep/gran 1000 0.1 0.1 warn", "refuse"),
    ("full", "fix ts all check/timestep/gran 1000 0.1 0.1 warn maybe", "refuse"),
    ("full", "fix ts all check/timestep/gran 1000 0.1 0.1 vmax x", "refuse"),
    ("full", "fix ms all mesh/surface file tri.stl type 1", "open"),
    ("full", "fix ms all mesh/surface file", "refuse"),
    ("full", "fix ms all mesh/surface files tri.stl type 1", "refuse"),
    ("full", "fix mm all move/mesh mesh", "refuse"),
    ("full", "fix mm all move/mesh mess m1 linear 0 0 1", "refuse"),
]


def _command(line: str) -> Command:
    (cmd,) = parse_script(line + "\n")
    return cmd


def verdict(line: str, atom_style: str | None = None) -> tuple[str, str | None]:
    """``check_syntax``'s verdict on a line and, when it refuses, LIGGGHTS' message."""
    cmd = _command(line)
    try:
        judged = check_syntax(cmd, atom_style=atom_style)
    except LiggghtsRefusal as exc:
        message = str(exc).split(": ", 1)[1].split("\n", 1)[0]
        return "refuse", message
    return ("ok" if judged is True else "open"), None  # STATE: the dry run judges the rest


def case_id(stage: str, line: str) -> str:
    """The key of a case in the verdict file."""
    return f"{stage}: {line}"


_ERROR = re.compile(r"^ERROR(?: on proc \d+)?: (.*?)(?: \([^()]*:\d+\))?$", re.M)


def run_liggghts(stage: str, line: str) -> dict[str, object]:
    """Run the base deck of ``stage`` plus ``line`` in a fresh folder.

    Returns whether LIGGGHTS refused (an ``ERROR`` line, an MPI abort or a crash), its message
    without the ``(file.cpp:line)`` tail (None when it was not printed), and the exit status.
    """
    with tempfile.TemporaryDirectory() as folder:
        for name, text in FILES.items():
            (Path(folder) / name).write_text(text)
        (Path(folder) / "in.case").write_text(STAGES[stage] + line + "\n")
        proc = subprocess.run(
            [*UNBUFFERED, LIGGGHTS or "liggghts", "-in", "in.case", "-log", "none", "-echo",
             "none"],
            cwd=folder, capture_output=True, text=True, errors="replace", timeout=60,
            stdin=subprocess.DEVNULL,
        )
    output = proc.stdout + proc.stderr
    found = _ERROR.search(output)
    # without stdbuf, error->one leaves no ERROR line, only MPI's abort notice;
    # status 1 without either is quit's (Error::done); other statuses are crashes
    aborted = "MPI_ABORT was invoked" in output
    return {"refused": found is not None or aborted or proc.returncode not in (0, 1),
            "error": found.group(1) if found else None, "status": proc.returncode}


def run_all() -> dict[str, dict[str, object]]:
    """LIGGGHTS' verdict on every case (the binary waits mostly, so 8 at a time)."""
    with ThreadPoolExecutor(8) as pool:
        results = pool.map(lambda case: run_liggghts(case[0], case[1]), CASES)
        return {case_id(s, line): r for (s, line, _), r in zip(CASES, results, strict=True)}


@functools.cache
def _recorded() -> dict[str, dict[str, object]]:
    return json.loads(VERDICTS.read_text()) if VERDICTS.exists() else {}


def _agrees(expected: str, message: str | None, truth: dict[str, object]) -> str | None:
    """Why a verdict contradicts LIGGGHTS' (None when it does not)."""
    if expected == "ok" and truth["refused"]:
        return f"LIGGGHTS refuses: {truth['error']}"
    if expected == "refuse" and not truth["refused"]:
        return "LIGGGHTS accepts"
    if (expected == "refuse" and message is not None and truth["error"] is not None
            and not message.startswith(str(truth["error"]))):  # the first line of a longer one
        return f"message {message!r} but LIGGGHTS says {truth['error']!r}"
    return None


@pytest.mark.parametrize(("stage", "line", "expected"), CASES,
                         ids=[case_id(s, line) for s, line, _ in CASES])
def test_verdict(stage, line, expected):
    assert verdict(line)[0] == expected


@pytest.mark.parametrize(("stage", "line", "expected"), CASES,
                         ids=[case_id(s, line) for s, line, _ in CASES])
def test_verdict_agrees_with_recorded_liggghts(stage, line, expected):
    truth = _recorded().get(case_id(stage, line))
    assert truth is not None, "not recorded: run python tests/test_grammar.py --regenerate"
    assert _agrees(expected, verdict(line)[1], truth) is None
    if stage != "empty":  # the other stages' atom style is granular
        assert _agrees(*verdict(line, atom_style="granular"), truth) is None


#: Every LIVE_STRIDE-th case runs live in the default suite; the rest with ``-m slow``.
LIVE_STRIDE = 20


@functools.cache
def _live(stage: str, line: str) -> dict[str, object]:
    return run_liggghts(stage, line)


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts 3.8.0 binary is not on PATH")
@pytest.mark.parametrize(("stage", "line", "expected"), [
    case if k % LIVE_STRIDE == 0 else pytest.param(*case, marks=pytest.mark.slow)
    for k, case in enumerate(CASES)], ids=[case_id(s, line) for s, line, _ in CASES])
def test_verdict_agrees_with_live_liggghts(stage, line, expected):
    truth = _live(stage, line)
    assert truth == _recorded().get(case_id(stage, line)), "stale verdict file: regenerate"
    assert _agrees(expected, verdict(line)[1], truth) is None


def _help_lists() -> dict[str, set[str]]:
    """The style lists printed by ``liggghts -h``, by section title."""
    text = subprocess.run([LIGGGHTS or "liggghts", "-h"], capture_output=True, text=True,
                          timeout=60, stdin=subprocess.DEVNULL).stdout
    sections: dict[str, set[str]] = {}
    current = None
    for row in text.splitlines():
        if row.startswith("* "):
            current = row[2:].rstrip(":").strip()
            sections[current] = set()
        elif current is not None:
            sections[current].update(row.split())
    return sections


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="the liggghts 3.8.0 binary is not on PATH")
def test_catalogue_equals_the_binary():
    lists = _help_lists()
    internal = {"MINIMIZE", "READ_RESTART", "RESPA", "STORE"}  # compiled in, not listed
    assert lists["Atom styles"] == STYLES["atom"]
    assert lists["Pair styles"] == STYLES["pair"]
    assert lists["Fix styles"] == STYLES["fix"] - internal
    assert lists["Compute styles"] == STYLES["compute"]
    assert lists["Region styles"] == STYLES["region"]
    assert lists["Dump styles"] == STYLES["dump"]
    assert lists["Command styles"] <= COMMANDS


_WORDS = sorted({w for _, line, _ in CASES for w in line.split()} | {"", "-", "1e400", "*"})


@settings(max_examples=300)
@given(st.sampled_from(CASES), st.lists(st.sampled_from(_WORDS), max_size=12),
       st.integers(0, 12))
def test_never_anything_but_a_verdict(case, words, cut):
    """Any words after a real command word give True, False, STATE or a LiggghtsRefusal."""
    head = case[1].split()[:1 + cut % 4]
    cmd = Command(head[0], tuple(head[1:] + words), 1, " ".join(head + words))
    try:
        assert check_syntax(cmd) in (True, False, STATE)
        check_syntax(cmd, dimension=2)
    except LiggghtsRefusal:
        pass


@pytest.mark.parametrize(("line", "style", "judged"), [
    ("dump d2 all custom 10 d2.dump id radius omegax tqz density", "granular", True),
    ("dump d2 all custom 10 d2.dump id radius omegax tqz density", "sphere", True),
    ("dump d2 all custom 10 d2.dump id radius", None, False),
    ("dump d2 all custom 10 d2.dump id radius", "atomic", False),
    ("dump d2 all custom 10 d2.dump id q", "granular", False),
    ("compute c2 all property/atom radius diameter", "granular", True),
    ("compute c2 all property/atom radius mol", "granular", False),
])
def test_atom_style_columns(line, style, judged):
    """The "full" stage is granular: its recorded verdicts back the granular rows."""
    assert check_syntax(_command(line), atom_style=style) is judged


def test_mass_of_granular_atoms():
    truth = _recorded()[case_id("full", "mass 1 1.0")]
    assert verdict("mass 1 1.0", atom_style="granular") == ("refuse", truth["error"])
    assert verdict("mass 1 1.0", atom_style="atomic") == ("open", None)


def _dispatch(cmd: Command) -> tuple[str, str]:
    """The (kind, name) a command's validator is registered under, as check_syntax finds it."""
    kinds = {"fix": ("fix", 2), "compute": ("compute", 2), "dump": ("dump", 2),
             "pair_style": ("pair", 0), "atom_style": ("atom", 0), "region": ("region", 1)}
    kind, index = kinds.get(cmd.name, ("", -1))
    return (kind, cmd.args[index]) if kind and len(cmd.args) > index else ("", cmd.name)


def test_every_validator_has_cases():
    covered = {("", _command(line).name) for _, line, _ in CASES}
    covered |= {_dispatch(_command(line)) for _, line, _ in CASES}
    registered = {(kind, name) for kind, table in _HANDLERS.items() for name in table}
    assert registered - covered == set()


@pytest.mark.parametrize(("line", "seeds"), [
    ("fix f2 all nve/sphere", []),
    ("fix t1 all particletemplate/sphere 15485863 atom_type 1", [(15485863, "t1")]),
    ("fix d1 all particledistribution/discrete 15485867 1 t1 1.0", [(15485867, "d1")]),
    ("fix i1 all insert/pack seed 32452843 distributiontemplate d1", [(32452843, "i1")]),
    ("fix i1 all insert/rate/region seed x", [(0, "i1")]),
    ("fix i1 all insert/pack", []),
    ("run 10", []),
])
def test_seed_words(line, seeds):
    assert seed_words(_command(line)) == seeds


if __name__ == "__main__":
    if sys.argv[1:] != ["--regenerate"]:
        sys.exit("usage: python tests/test_grammar.py --regenerate")
    VERDICTS.write_text(json.dumps(run_all(), indent=1, sort_keys=True) + "\n")
    print(f"wrote {len(CASES)} verdicts to {VERDICTS}")
