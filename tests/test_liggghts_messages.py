"""The LIGGGHTS error texts that ``epsd3 run`` reproduces are a contract: one deck per text.

For every ``cmd.error("...")`` text of ``src/epsd3/liggghts/script.py`` that is LIGGGHTS 3.8.0's own
(found verbatim in its source), :data:`CASES` has a minimal deck that triggers it. Three
checks per case:

* :func:`epsd3.liggghts.script.run_script` raises an epsd3 error whose message contains the text
  (it may carry a ``file:line:`` prefix and the command after it);
* the text equals the ``ERROR`` line LIGGGHTS printed for the same deck, recorded in
  ``tests/data/messages.json`` (``python tests/test_liggghts_messages.py --regenerate``);
* with ``liggghts`` on PATH (marker ``liggghts``), the binary's ``ERROR`` line today.

A LIGGGHTS ``ERROR`` line reads ``ERROR: TEXT (../file.cpp:N)`` or
``ERROR on proc 0: TEXT (../file.cpp:N)``; :func:`liggghts_error` keeps ``TEXT``.
"""

from __future__ import annotations

import io
import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from epsd3.errors import Epsd3Error
from epsd3.liggghts.script import run_script

#: One text in so many is checked against the live binary in the default suite.
LIVE_STRIDE = 8
LIGGGHTS = shutil.which("liggghts")
#: ``error->one`` aborts before stdout is flushed to a pipe: its ERROR line needs this.
UNBUFFERED = ["stdbuf", "-o0"] if shutil.which("stdbuf") else []
RECORDED = Path(__file__).parent / "data" / "messages.json"
#: LIGGGHTS-PUBLIC 3.8.0 sources (git), read by ``--regenerate`` only.
MIRROR = Path("/work/.mirror/CFDEMproject+LIGGGHTS-PUBLIC/repo")

#: The commands before the box.
HEAD = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
"""
def box(ntypes: int = 1) -> str:
    """:data:`HEAD` and a box of ``ntypes`` atom types."""
    return HEAD + ("region domain block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box\n"
                   f"create_box {ntypes} domain\n")


def pair(ntypes: int = 1) -> str:
    """A box, its properties and the granular pair style (no ``pair_coeff`` yet)."""
    per_type = " ".join(["1e7"] * ntypes), " ".join(["0.3"] * ntypes)

    def matrix(v: str) -> str:
        return f"{ntypes} " + " ".join([v] * ntypes * ntypes)

    return box(ntypes) + f"""neighbor 0.002 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype {per_type[0]}
fix m2 all property/global poissonsRatio peratomtype {per_type[1]}
fix m3 all property/global coefficientRestitution peratomtypepair {matrix("0.5")}
fix m4 all property/global coefficientFriction peratomtypepair {matrix("0.5")}
fix m5 all property/global coefficientRollingFriction peratomtypepair {matrix("0.1")}
fix m6 all property/global coefficientRollingViscousDamping peratomtypepair {matrix("0.3")}
fix m7 all property/global rollingStiffness scalar 2.25
pair_style gran model hertz tangential history rolling_friction epsd3
"""


def atom(atom_type: int = 1, ntypes: int = 1) -> str:
    """One sphere of ``atom_type`` in that box, integrated: a deck that runs."""
    return pair(ntypes) + f"""pair_coeff * *
timestep 1e-5
create_atoms {atom_type} single 0.0 0.0 0.0 units box
set atom 1 diameter 0.01 density 2500
fix integr all nve/sphere
"""


BOX, PAIR, ATOM = box(), pair(), atom()

#: 2D box (periodic z, as LIGGGHTS requires).
TWO_D = """atom_style granular
atom_modify map array
dimension 2
boundary f f p
newton off
communicate single vel yes
units si
region domain block -0.1 0.1 -0.1 0.1 -0.01 0.01 units box
create_box 1 domain
"""

def stl(*tris: tuple, name: str = "p.stl") -> str:
    """``print`` lines that write an ASCII STL of the triangles ``tris`` (both LIGGGHTS and
    epsd3 write the file, next to the deck)."""
    out = [f'print "solid a" file {name}']
    for t in tris:
        out += [f'print "facet normal 0 0 1" append {name}', f'print "outer loop" append {name}']
        out += [f'print "vertex {x} {y} {z}" append {name}' for x, y, z in t]
        out += [f'print "endloop" append {name}', f'print "endfacet" append {name}']
    return "\n".join([*out, f'print "endsolid a" append {name}']) + "\n"


#: Two triangles of a square in the box's z = -0.05 plane, written by :func:`stl`.
SQUARE = stl(((-0.05, -0.05, -0.05), (0.05, -0.05, -0.05), (0.05, 0.05, -0.05)),
             ((-0.05, -0.05, -0.05), (0.05, 0.05, -0.05), (-0.05, 0.05, -0.05)))
MESH = "fix m all mesh/surface file p.stl type 1"
MESH_WALL = ("fix w all wall/gran model hertz tangential history rolling_friction epsd3 mesh "
             "n_meshes 1 meshes m\n")
#: A box and the square as the mesh ``cad``, for the movers.
MOVED = BOX + SQUARE + "fix cad all mesh/surface file p.stl type 1\n"

#: A sphere template, its distribution and the start of a ``fix insert/stream`` (no face).
STREAM = ATOM + (
    "fix t1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius "
    "constant 0.002\nfix d1 all particledistribution/discrete 32452843 1 t1 1.0\n"
    "fix ins all insert/stream seed 32452867 distributiontemplate d1 nparticles 10 "
    "particlerate 100 vel constant 0 0 -1")

#: No atom yet, a template, its distribution and an insert/rate/region fix ``ins``.
RATE = PAIR + (
    "pair_coeff * *\ntimestep 1e-5\n"
    "fix t1 all particletemplate/sphere 15485863 atom_type 1 density constant 2500 radius "
    "constant 0.002\nfix d1 all particledistribution/discrete 32452843 1 t1 1.0\n"
    "region src block -0.05 0.05 -0.05 0.05 -0.05 0.05 units box\n"
    "fix ins all insert/rate/region seed 32452867 distributiontemplate d1 nparticles 10 "
    "particlerate 1000 insert_every 100 region src\n")

#: Message -> deck. Only texts found verbatim in the LIGGGHTS-PUBLIC 3.8.0 source.
CASES: dict[str, str] = {
    # before the box
    "Illegal units command": HEAD + "units si si\n",
    "Illegal dimension command": "dimension 4\n",
    "Illegal boundary command": "boundary f f\n",
    "Both sides of boundary must be periodic": "boundary pf f f\n",
    "Illegal newton command": "newton maybe\n",
    "Illegal communicate command": "communicate\n",
    "Illegal atom_modify command": "atom_modify map\n",
    "Illegal region command": "region r1\n",
    "Illegal region block command": "region r1 block 1 0 0 1 0 1 units box\n",
    "Reuse of region ID": ("region r1 block 0 1 0 1 0 1 units box\n"
                           "region r1 block 0 1 0 1 0 1 units box\n"),
    "Delete region ID does not exist": "region nosuch delete\n",
    "Illegal region cylinder command": "region c cylinder w 0 0 1 0 1\n",
    "Illegal region sphere command": "region s sphere 0 0 0 -1\n",
    "Illegal radius in region cone command": "region c cone z 0 0 0 0 0 1\n",
    "Illegal cone length in region cone command": "region c cone z 0 0 1 0 1 1\n",
    "Cannot use region INF or EDGE when box does not exist":
        "region r1 block INF 1 0 1 0 1 units box\n",
    "Illegal create_box command": HEAD + "create_box\n",
    "Create_box region ID does not exist": HEAD + "create_box 1 nosuch\n",
    "Create_box region does not support a bounding box":
        HEAD + "region out block 0 1 0 1 0 1 side out units box\ncreate_box 1 out\n",
    "Cannot run 2d simulation with nonperiodic Z dimension":
        "atom_style granular\ndimension 2\nboundary f f f\n"
        "region domain block 0 1 0 1 -0.1 0.1 units box\ncreate_box 1 domain\n",
    "Illegal lattice command": "lattice sc\n",
    "Lattice style incompatible with simulation dimension": "dimension 2\nlattice sc 0.01\n",
    "Lattice spacings are invalid": "lattice sc 0.01 spacing 0 1 1\n",
    "Lattice orient vectors are not orthogonal": "lattice sc 0.01 orient x 1 1 0\n",
    "Lattice orient vectors are not right-handed":
        "lattice sc 0.01 orient x 0 1 0 orient y 1 0 0\n",
    "Lattice settings are not compatible with 2d simulation":
        "dimension 2\nlattice sq 0.01 origin 0 0 0.5\n",
    # after the box
    "Cannot create_box after simulation box is defined": BOX + "create_box 1 domain\n",
    "Units command after simulation box is defined": BOX + "units si\n",
    "Dimension command after simulation box is defined": BOX + "dimension 3\n",
    "Atom_style command after simulation box is defined": BOX + "atom_style granular\n",
    "Boundary command after simulation box is defined": BOX + "boundary f f f\n",
    "Cannot read_data after simulation box is defined": BOX + "read_data data.none\n",
    "Illegal create_atoms command": BOX + "create_atoms 1\n",
    "Invalid atom type in create_atoms command": BOX + "create_atoms 2 single 0 0 0 units box\n",
    "Create_atoms region ID does not exist": BOX + "lattice sc 0.01\ncreate_atoms 1 region no\n",
    "Illegal create_atoms command, 'all_in' > 0 required":
        BOX + "lattice sc 0.01\nregion r block 0 1 0 1 0 1\ncreate_atoms 1 region r all_in 0\n",
    "Illegal create_atoms command, 'all_in' can only be used together with region":
        BOX + "lattice sc 0.01\ncreate_atoms 1 box all_in 0.01\n",
    "Invalid basis setting in create_atoms command":
        BOX + "lattice sc 0.01\ncreate_atoms 1 box basis 2 1\n",
    "Cannot create atoms with undefined lattice": BOX + "create_atoms 1 box\n",
    "Set command with no atoms existing": BOX + "set atom 1 diameter 0.01\n",
    "Illegal set command": ATOM + "set atom 1 diameter\n",
    "Could not find set group ID": ATOM + "set group nosuch diameter 0.01\n",
    "Set region ID does not exist": ATOM + "set region nosuch diameter 0.01\n",
    "Invalid diameter in set command": ATOM + "set atom 1 diameter -1\n",
    "Invalid density in set command": ATOM + "set atom 1 density 0\n",
    "Invalid mass in set command": ATOM + "set atom 1 mass 0\n",
    "Invalid value in set command": ATOM + "set atom 1 type 5\n",
    "Variable name for set command does not exist": ATOM + "set atom 1 diameter v_nosuch\n",
    "Variable for set command is invalid style":
        ATOM + "variable d equal 0.01\nset atom 1 diameter v_d\n",
    "Illegal group command": ATOM + "group g1\n",
    "Could not find group delete group ID": ATOM + "group nosuch delete\n",
    "Cannot delete group all": ATOM + "group all delete\n",
    "Too many groups": ATOM + "".join(f"group g{k} id 1\n" for k in range(32)),
    "Group region ID does not exist": ATOM + "group g1 region nosuch\n",
    "Variable name for group does not exist": ATOM + "group g1 variable nosuch\n",
    "Variable for group is invalid style": ATOM + "variable e equal 1\ngroup g1 variable e\n",
    "Atom types must start from 1 for granular simulations": atom(2, ntypes=2) + "run 1\n",
    "Pair_coeff command before pair_style is defined": BOX + "pair_coeff * *\n",
    "All pair coeffs are not set": PAIR + "timestep 1e-5\nrun 1\n",
    "Pair granular with shear history requires newton pair off":
        PAIR.replace("newton off", "newton on") + "pair_coeff * *\ntimestep 1e-5\nrun 1\n",
    "Illegal fix command": ATOM + "fix f1 all\n",
    "Using a fix insert/* ID twice, which is not possible. Please use different ID":
        RATE + "fix ins all insert/pack seed 49979687 distributiontemplate d1\n",
    "Illegal simulation box":
        RATE.replace("boundary f f f", "boundary f f s") + "fix integr all nve/sphere\nrun 1\n",
    "Replacing a fix, but new style != old style":
        ATOM + "fix integr all gravity 9.81 vector 0 0 -1\n",
    "Illegal fix addforce command": ATOM + "fix a all addforce 1 0\n",
    "Cannot use fix enforce2d with 3d simulation": ATOM + "fix e all enforce2d\nrun 1\n",
    "Illegal fix enforce2d command": TWO_D + "fix e all enforce2d extra\n",
    "Illegal unfix command": ATOM + "unfix\n",
    "Could not find fix ID to delete": ATOM + "unfix nosuch\n",
    "Illegal timestep command": BOX + "timestep\n",
    "Illegal neighbor command": BOX + "neighbor 0.001\n",
    "Illegal neigh_modify command": BOX + "neigh_modify delay\n",
    "Illegal compute command": ATOM + "compute c1 all\n",
    "Reuse of compute ID": ATOM + "compute c1 all erotate/sphere\ncompute c1 all erotate/sphere\n",
    "Illegal compute reduce command": ATOM + "compute r all reduce sum\n",
    "Compute ID for compute reduce does not exist":
        ATOM + "compute r all reduce sum c_nosuch\nthermo_style custom step c_r\nrun 1\n",
    "Compute reduce variable is not atom-style variable":
        ATOM + "variable e equal 1\ncompute r all reduce sum v_e\n"
               "thermo_style custom step c_r\nrun 1\n",
    "Could not find compute ID to delete": ATOM + "uncompute nosuch\n",
    "Illegal thermo command": ATOM + "thermo\n",
    "Illegal thermo_style command": ATOM + "thermo_style\n",
    "Illegal thermo_modify command": ATOM + "thermo_modify\n",
    "Could not find thermo custom compute ID": ATOM + "thermo_style custom step c_nosuch\nrun 1\n",
    "Could not find thermo custom fix ID": ATOM + "thermo_style custom step f_nosuch[1]\nrun 1\n",
    "Illegal fix check/timestep/gran command, not enough arguments":
        ATOM + "fix ts all check/timestep/gran 10 0.1\n",
    "Thermo compute does not compute scalar":
        ATOM + "compute c1 all contact/atom\nthermo_style custom step c_c1\nrun 1\n",
    "Illegal dump command": ATOM + "dump d all custom\n",
    "Reuse of dump ID": ATOM + "dump d all custom 1 dump.a id\ndump d all custom 1 dump.b id\n",
    "Illegal dump_modify command": ATOM + "dump d all custom 1 dump.a id\ndump_modify d\n",
    "Could not find undump ID": ATOM + "undump nosuch\n",
    "Could not find dump custom compute ID": ATOM + "dump d all custom 1 dump.a id c_nosuch\n",
    "Could not find dump custom variable name":
        ATOM + "dump d all custom 1 dump.a id v_nosuch\nrun 1\n",
    "Dump custom variable is not atom-style variable":
        ATOM + "variable e equal 1\ndump d all custom 1 dump.a id v_e\nrun 1\n",
    "Could not find dump local compute ID": ATOM + "dump d all local 1 dump.a c_nosuch\nrun 1\n",
    "Dump local compute does not compute local info":
        ATOM + "compute c1 all contact/atom\ndump d all local 1 dump.a c_c1\nrun 1\n",
    "Dump local compute does not calculate local vector":
        ATOM + "compute p all pair/gran/local pos\ndump d all local 1 dump.a c_p\nrun 1\n",
    "Dump local compute vector is accessed out-of-range":
        ATOM + "compute p all pair/gran/local pos\ndump d all local 1 dump.a c_p[99]\nrun 1\n",
    "Illegal run command": ATOM + "run\n",
    "Invalid run command N value": ATOM + "run -1\n",
    # atoms moved, given velocities and deleted (issue 10)
    "Illegal displace_atoms command": ATOM + "displace_atoms all foo 1 2 3\n",
    "Zero length rotation vector with displace_atoms":
        ATOM + "displace_atoms all rotate 0 0 0 0 0 0 90\n",
    "Invalid displace_atoms rotate axis for 2d":
        TWO_D + "create_atoms 1 single 0 0 0 units box\ndisplace_atoms all rotate 0 0 0 1 0 0 90\n",
    "Illegal velocity command": ATOM + "velocity all create 1.0 10007\n",
    "Could not find compute_modify ID": ATOM + "compute_modify nosuch dynamic yes\n",
    "Illegal compute temp command": ATOM + "compute t all temp extra\n",
    "Illegal compute_modify command": ATOM + "compute_modify thermo_temp dynamic\n",
    "Illegal fix print command": ATOM + "fix p all print 10\n",
    "Illegal write_data command": ATOM + "write_data\n",
    "Illegal write_dump command": ATOM + "write_dump all\n",
    "Invalid run command start/stop value": ATOM + "run 10 start -5\n",
    "No dump custom/vtk arguments specified": ATOM + "dump d all custom/vtk 1 a.vtk\n",
    "Run command start value is after start of run": ATOM + "run 10 start 5\n",
    "Run command stop value is before end of run": ATOM + "run 10 stop 5\n",
    "Velocity command with no atoms existing": BOX + "velocity all set 0 0 0\n",
    "Variable name for velocity set does not exist": ATOM + "velocity all set v_nope 0 0\n",
    "Variable for velocity set is invalid style":
        ATOM + "variable s string hello\nvelocity all set v_s 0 0\n",
    "Cannot set non-zero z velocity for 2d simulation":
        TWO_D + "create_atoms 1 single 0 0 0 units box\nvelocity all set 0 0 1\n",
    "Cannot set variable z velocity for 2d simulation":
        TWO_D + "create_atoms 1 single 0 0 0 units box\nvariable w equal 1\n"
        "velocity all set 0 0 v_w\n",
    "Velocity ramp in z for a 2d problem":
        TWO_D + "create_atoms 1 single 0 0 0 units box\nvelocity all ramp vz 0 1 x 0 1\n",
    "Cannot zero momentum of no atoms": ATOM + "group none type 2\nvelocity none zero linear\n",
    "Illegal delete_atoms command": ATOM + "delete_atoms foo\n",
    "Could not find delete_atoms region ID": ATOM + "delete_atoms region nosuch\n",
    "Delete_atoms requires a pair style be defined":
        BOX + "create_atoms 1 single 0 0 0 units box\ndelete_atoms overlap 0.001 all all\n",
    "Invalid seed for Marsaglia random # generator":
        ATOM + "region r block -1 1 -1 1 -1 1 units box\ndelete_atoms porosity r 0.5 1000000007\n",
    "Invalid random number seed in set command": ATOM + "set group all type/fraction 1 0.5 0\n",
    "Cannot set this attribute for this atom style": ATOM + "set group all quat/random 10007\n",
    # fix insert/stream's words (its face's settings: tests/test_insert_stream.py)
    "Fix insert/stream (id ins): Could not find fix mesh/surface id you provided":
        STREAM + " insertion_face nosuch extrude_length 0.01\n",
    "Fix insert/stream (id ins): The fix belonging to the id you provided is not of type mesh":
        STREAM + " insertion_face m1 extrude_length 0.01\n",
    "Fix insert/stream (id ins): invalid extrude_length": STREAM + " extrude_length -1\n",
    "Fix insert/stream (id ins): 'duration' can not be < 1": STREAM + " duration 0\n",
    "Fix insert/stream (id ins): expecting 'yes' or 'no' for 'parallel'":
        STREAM + " parallel maybe\n",
    "Fix insert/stream (id ins): must define an insertion face":
        STREAM + " extrude_length 0.01\nrun 1\n",
    "Fix insert/stream (id ins): command requires a planar face for insertion":
        ATOM + stl(((-0.05, -0.05, -0.05), (0.05, -0.05, -0.05), (0.05, 0.05, -0.05)),
                   ((-0.05, -0.05, -0.05), (0.05, 0.05, -0.05), (-0.05, 0.05, -0.04)))
        + MESH + "\n" + STREAM[len(ATOM):] + " insertion_face m extrude_length 0.01\nrun 1\n",
    "Fix insert/stream (id ins): insertion velocity projected on face normal is < 1e-3":
        ATOM + SQUARE + MESH + "\n" + STREAM[len(ATOM):].replace("vel constant 0 0 -1",
                                                          "vel constant 1 0 0")
        + " insertion_face m extrude_length 0.01\nrun 1\n",
    "Fix insert/stream (id ins): must define either 'insert_every' or 'extrude_length'":
        ATOM + SQUARE + MESH + "\n" + STREAM[len(ATOM):] + " insertion_face m\nrun 1\n",
    "Fix insert/stream (id ins): 'extrude_length' is too small":
        ATOM + SQUARE + MESH + "\n" + STREAM[len(ATOM):] + " insertion_face m extrude_length "
        "0.005\nrun 1\n",
    "Fix insert/stream (id ins): 'duration' > 'insert_every' not allowed":
        ATOM + SQUARE + MESH + "\n" + STREAM[len(ATOM):].replace("vel", "insert_every 100 vel")
        + " insertion_face m duration 200\nrun 1\n",
    "Fix insert/stream (id ins): using all_in yes requires you to use a fix mesh/surface/planar":
        ATOM + SQUARE + MESH + "\n" + STREAM[len(ATOM):] + " all_in yes insertion_face m "
        "extrude_length 0.01\nrun 1\n",
    "No overlap of box and region for create_atoms":
        BOX + "region far block 1 2 1 2 1 2 units box\ncreate_atoms 1 random 10007 15485863 far\n",
    # fix move/mesh
    "Illegal fix move/mesh command, you need to specify a mesh":
        MOVED + "fix mv all move/mesh mesh cad\n",
    "Illegal fix move/mesh command, expecting keyword 'mesh'":
        MOVED + "fix mv all move/mesh mess cad linear 0 0 1\n",
    "Illegal fix move/mesh command, illegal mesh ID provided":
        MOVED + "fix mv all move/mesh mesh nosuch linear 0 0 1\n",
    "Mesh movement type not available": MOVED + "fix mv all move/mesh mesh cad spin 0 0 1\n",
    "Not enough arguments for movement type rotate":
        MOVED + "fix mv all move/mesh mesh cad rotate origin 0 0 0 axis 0 0 1\n",
    "Not enough arguments for movement type viblin":
        MOVED + "fix mv all move/mesh mesh cad viblin axis 0 0 1\n",
    "Not enough arguments for movement type vibrot":
        MOVED + "fix mv all move/mesh mesh cad vibrot origin 0 0 0\n",
    "order can be at most 30 and must be greater 0":
        MOVED + "fix mv all move/mesh mesh cad vibrot origin 0 0 0 axis 0 0 1 order 0 a\n",
    "Expected keyword 'period'":
        MOVED + "fix mv all move/mesh mesh cad wiggle amplitude 0 0 1 periode 0.1\n",
    "Expected keyword 'origin'":
        MOVED + "fix mv all move/mesh mesh cad riggle point 0 0 0 axis 0 0 1 period 1 "
        "amplitude 5\n",
    "Variable name 2 for fix move/mesh linear/variable does not exist":
        MOVED + "variable vx equal 0.1\nfix mv all move/mesh mesh cad linear/variable v_vx "
        "v_vy v_vx\n",
    "Variable name 1 for fix move/mesh rotate/variable does not exist":
        MOVED + "fix mv all move/mesh mesh cad rotate/variable origin 0 0 0 axis 0 0 1 omega "
        "v_w\n",
    "Illegal deletion of a fix move/mesh. There is another fix move/mesh command active on "
    "the same mesh. Superposed fix move/mesh commands must be unfixed in reverse order of "
    "creation": MOVED + "fix mv1 all move/mesh mesh cad linear 0 0 1\n"
    "fix mv2 all move/mesh mesh cad linear 1 0 0\nunfix mv1\n",
    "Illegal fix move/mesh command, cannot apply move to a mesh using keywords 'velocity' or "
    "'angular_velocity'": BOX + SQUARE + "fix cad all mesh/surface file p.stl type 1 "
    "surface_vel 0.1 0 0\nfix mv all move/mesh mesh cad linear 0 0 1\n",
    # fix mesh/surface, wall/gran mesh, dump mesh/stl and mesh/vtk
    "Cannot open mesh file nosuch.stl": BOX + "fix m all mesh/surface file nosuch.stl type 1\n",
    "Illegal command, file name too short for input of triangular mesh":
        BOX + "fix m all mesh/surface file a.st type 1\n",
    "Illegal command, need either an STL file or a VTK file as input for triangular mesh.":
        BOX + SQUARE + 'print "x" file p.txt\nfix m all mesh/surface file p.txt type 1\n',
    "Fix mesh/surface (id m): not enough arguments - at least keyword 'file' and a filename are "
    "required.": BOX + "fix m all mesh/surface file\n",
    "Fix mesh/surface (id m): expecting keyword 'file' or 'fix'":
        BOX + "fix m all mesh/surface flie p.stl type 1\n",
    "Fix mesh/surface (id m): expecting keyword 'type'": BOX + SQUARE + MESH[:-7] + "\n",
    "Fix mesh/surface (id m): 'type' > 0 required": BOX + SQUARE + MESH[:-1] + "0\n",
    "Fix mesh/surface (id m): expecing 'yes' or 'no' for 'verbose'":
        BOX + SQUARE + MESH + " verbose maybe\n",
    "Fix mesh/surface (id m): expecing 'auto_remove_duplicates' or 'no' for 'heal'":
        BOX + SQUARE + MESH + " heal maybe\n",
    "Fix mesh/surface (id m): 0 < precision < 0.001 required":
        BOX + SQUARE + MESH + " precision 0.1\n",
    "Fix mesh/surface (id m): Region ID does not exist": BOX + SQUARE + MESH + " region no\n",
    "Fix mesh: can not open file for 'element_exclusion_list' for reading":
        BOX + SQUARE + MESH + " element_exclusion_list read nosuch.txt\n",
    "Fix mesh/surface (id m): expecing 'read' or 'write' after 'element_exclusion_list'":
        BOX + SQUARE + MESH + " element_exclusion_list maybe x.txt\n",
    "Fix mesh/surface (id m): not enough arguments": BOX + SQUARE + MESH + " move 1 2\n",
    "Fix mesh/surface (id m): expecting keyword 'axis' after keyword 'rotate'":
        BOX + SQUARE + MESH + " rotate axes 1 0 0 angle 3\n",
    "Fix mesh/surface (id m): expecting keyword 'angle' after axis definition":
        BOX + SQUARE + MESH + " rotate axis 1 0 0 angel 3\n",
    "Fix mesh/surface (id m): illegal magnitude of rotation axis":
        BOX + SQUARE + MESH + " rotate axis 0 0 0 angle 3\n",
    "Fix mesh/surface (id m): expecting 'yes' or 'no' after 'curvature_tolerant'":
        BOX + SQUARE + MESH + " curvature_tolerant maybe\n",
    "Fix mesh/surface (id m): unknown keyword or wrong keyword order: scale":
        BOX + SQUARE + MESH + " curvature 10 scale 2\n",
    "Fix mesh/surface/planar (id m): unknown keyword or wrong keyword order: foo":
        BOX + SQUARE + "fix m all mesh/surface/planar file p.stl type 1 foo\n",
    "Fix mesh/surface/foo (id m): unknown keyword in style definition: mesh/surface/foo (foo)":
        BOX + SQUARE + "fix m all mesh/surface/foo file p.stl type 1\n",
    "Fix mesh/surface (id m): cannot use 'surface_vel' and 'surface_ang_vel' together":
        BOX + SQUARE + MESH + " surface_vel 1 0 0 surface_ang_vel origin 0 0 0 axis 0 0 1 "
        "omega 1\n",
    "Fix mesh/surface (id m): 'axis' vector must me non-zero":
        BOX + SQUARE + MESH + " surface_ang_vel origin 0 0 0 axis 0 0 0 omega 1\n",
    "Fix mesh/surface (id m): expecting keyword 'origin' after 'rotation'":
        BOX + SQUARE + MESH + " surface_ang_vel origni 0 0 0 axis 0 0 1 omega 1\n",
    "Fix mesh/surface (id m): expecting keyword 'axis' after definition of 'origin'":
        BOX + SQUARE + MESH + " surface_ang_vel origin 0 0 0 axes 0 0 1 omega 1\n",
    "Fix mesh/surface (id m): expecting keyword 'omega' after definition of 'axis'":
        BOX + SQUARE + MESH + " surface_ang_vel origin 0 0 0 axis 0 0 1 omgea 1\n",
    "Expecting ASCII VTK mesh file, cannot continue":
        BOX + 'print "vtk" file p.vtk\nprint "mesh" append p.vtk\nprint "BINARY" append p.vtk\n'
        "fix m all mesh/surface file p.vtk type 1\n",
    "Expecting ASCII VTK unstructured grid mesh file, cannot continue":
        BOX + 'print "vtk" file p.vtk\nprint "mesh" append p.vtk\nprint "ASCII" append p.vtk\n'
        'print "DATASET UNSTRUCTURED_GRID" append p.vtk\n'
        "fix m all mesh/surface file p.vtk type 1\n",
    "Corrupt or unknown STL file: New facet begins without closing prior facet.":
        BOX + 'print "solid a" file p.stl\nprint "facet normal 0 0 1" append p.stl\n'
        'print "facet normal 0 0 1" append p.stl\n' + MESH + "\n",
    "Corrupt or unknown STL file: Number of vertices not equal to three (no triangle).":
        BOX + 'print "solid a" file p.stl\nprint "facet normal 0 0 1" append p.stl\n'
        'print "outer loop" append p.stl\nprint "endloop" append p.stl\n'
        'print "endfacet" append p.stl\n' + MESH + "\n",
    "Mesh error - root causes: (a) mesh empty or (b) dimensions too small - use different unit "
    "system": ATOM + stl() + MESH + "\nrun 1\n",
    "Mesh (id m): All 2 mesh elements have been lost / left the domain.":
        ATOM + SQUARE + MESH + " move 1 0 0\nrun 1\n",
    "Mesh (id m): 1 mesh elements have been lost / left the domain.":
        ATOM + stl(((-0.05, -0.05, -0.05), (0.05, -0.05, -0.05), (0.05, 0.05, -0.05)),
                   ((0.5, 0.5, 0), (0.6, 0.5, 0), (0.6, 0.6, 0))) + MESH + "\nrun 1\n",
    "Mesh m: elements 1 and 0 (lines 9 and 2) are duplicate":
        ATOM + stl(((-0.05, -0.05, -0.05), (0.05, -0.05, -0.05), (0.05, 0.05, -0.05)),
                   ((-0.05, -0.05, -0.05), (0.05, -0.05, -0.05), (0.05, 0.05, -0.05)))
        + MESH + "\nrun 1\n",
    "Fix wall/gran (id w): could not find fix mesh id you provided":
        ATOM + MESH_WALL.replace("meshes m", "meshes nosuch"),
    "Fix wall/gran (id w): the fix belonging to the id you provided is not of type mesh":
        ATOM + MESH_WALL.replace("meshes m", "meshes m1"),
    "Fix wall/gran (id w): 'n_meshes' > 0 required": ATOM + MESH_WALL.replace("n_meshes 1",
                                                                              "n_meshes 0"),
    "Fix wall/gran (id w): have to use keyword 'mesh' before using 'n_meshes'":
        ATOM + MESH_WALL.replace(" mesh n_meshes", " n_meshes"),
    "Fix wall/gran (id w): not enough arguments": ATOM + SQUARE + MESH + "\n"
        + MESH_WALL.replace("n_meshes 1", "n_meshes 2"),
    "Please increase the number of atom types in the 'create_box' command to match the number "
    "of atom types you use in the simulation":
        ATOM + SQUARE + MESH[:-1] + "3\n" + MESH_WALL + "run 1\n",
    "Fix mesh/surface (id m): can not unfix while dump command is active on mesh":
        BOX + SQUARE + MESH + "\ndump d all mesh/stl 1 x*.stl\nunfix m\n",
    "Fix mesh/surface (id m): can not unfix while fix wall/gran command is active on mesh; need "
    "to unfix fix wall/gran first, then mesh": ATOM + SQUARE + MESH + "\n" + MESH_WALL
        + "unfix m\n",
    "You should use a filename like 'dump*.stl' for the 'mesh/stl' command to produce one file "
    "per time-step": ATOM + SQUARE + MESH + "\ndump d all mesh/stl 1 x.stl\nrun 0\n",
    "Illegal dump mesh/stl command, unknown keyword or mesh":
        BOX + SQUARE + MESH + "\ndump d all mesh/stl 1 x*.stl foo\n",
    "Illegal dump mesh/stl command, not enough arguments":
        BOX + SQUARE + MESH + "\ndump d all mesh/stl 1 x*.stl region\n",
    "Illegal dump mesh/stl command, region ID does not exist":
        BOX + SQUARE + MESH + "\ndump d all mesh/stl 1 x*.stl region nosuch\n",
    "Dump mesh/vtk: No dump quantity selected":
        BOX + SQUARE + MESH + "\ndump d all mesh/vtk 1 x*.vtk\n",
    "Dump mesh/vtk: wrong argument for 'output'":
        BOX + SQUARE + MESH + "\ndump d all mesh/vtk 1 x*.vtk output foo id\n",
    "Dump mesh/vtk: not enough arguments for 'interpolate'":
        BOX + SQUARE + MESH + "\ndump d all mesh/vtk 1 x*.vtk output\n",
    "dump mesh/vtk: Could not find allowed filetype for serial writing. Allowed file extensions "
    "for this dump style are: .vtk .vtp .pvtp":
        BOX + SQUARE + MESH + "\ndump d all mesh/vtk 1 x*.vtu id\n",
}


def liggghts_error(stdout: str) -> str | None:
    """The text of the first ``ERROR`` line of a LIGGGHTS run, without the source location."""
    for line in stdout.splitlines():
        match = re.match(r"ERROR(?: on proc \d+)?: (.*?)(?: \([^()]*:\d+\))?$", line.strip())
        if match:
            return match.group(1)
    return None


def run_liggghts(deck: str) -> str | None:
    """The ``ERROR`` text LIGGGHTS prints for ``deck`` (None if it ran without one)."""
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "in.deck").write_text(deck)
        done = subprocess.run([*UNBUFFERED, LIGGGHTS, "-in", "in.deck", "-log", "none",
                               "-echo", "none"],
                              cwd=tmp, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              timeout=60)
    return liggghts_error(done.stdout.decode("latin-1"))  # it may print garbage bytes


def epsd3_error(deck: str, tmp_path: Path) -> str:
    """The message of the epsd3 error that ``epsd3 run`` raises for ``deck``."""
    path = tmp_path / "in.deck"
    path.write_text(deck)
    with pytest.raises(Epsd3Error) as info:
        run_script(path, log=io.StringIO())
    return str(info.value)


def recorded() -> dict:
    return json.loads(RECORDED.read_text())


def runner_texts() -> set[str]:
    """The constant texts of ``cmd.error("...")`` in the runner: ``src/epsd3/liggghts/script.py``
    and its command modules ``src/epsd3/liggghts/commands/*.py``."""
    folder = Path(__file__).parents[1] / "src" / "epsd3" / "liggghts"
    source = "".join(path.read_text() for path in [folder / "script.py",
                                                   *sorted(folder.glob("commands/*.py"))])
    return set(re.findall(r'cmd\.error\("([^"{}]*)"\)', source))


def test_every_liggghts_text_of_the_runner_has_a_case() -> None:
    """Each text of the runner is classified, and each of LIGGGHTS' own has a case.

    The classification (found verbatim in the LIGGGHTS source or not) is made by
    ``--regenerate``; a new text fails here until it is regenerated.
    """
    data = recorded()
    texts = runner_texts()
    unknown = sorted(texts - set(data["liggghts_texts"]) - set(data["epsd3_texts"]))
    assert not unknown, f"new texts, run --regenerate to classify them: {unknown}"
    missing = sorted(t for t in texts & set(data["liggghts_texts"]) if t not in CASES)
    assert not missing, f"LIGGGHTS texts without a case: {missing}"


@pytest.mark.parametrize("message", sorted(CASES))
def test_recorded_liggghts_error_is_the_text(message: str) -> None:
    assert recorded()["cases"][message] == {"deck": CASES[message], "liggghts": message}


#: Texts whose LIGGGHTS deck epsd3 does not refuse with them yet (strict xfail: fix, then drop).
KNOWN: dict[str, str] = {}


@pytest.mark.parametrize("message", [
    pytest.param(m, marks=pytest.mark.xfail(strict=True, reason=KNOWN[m])) if m in KNOWN else m
    for m in sorted(CASES)])
def test_epsd3_run_raises_the_liggghts_text(message: str, tmp_path: Path) -> None:
    got = epsd3_error(CASES[message], tmp_path)
    assert message in got, f"expected LIGGGHTS' {message!r}, got {got!r}"


@pytest.mark.liggghts
@pytest.mark.skipif(LIGGGHTS is None, reason="liggghts is not on PATH")
# every LIVE_STRIDE-th text in the default suite, all of them with -m slow: the recorded texts
# (tests/data/messages.json, checked above) are what this binary printed when they were made
@pytest.mark.parametrize("message", [
    m if k % LIVE_STRIDE == 0 else pytest.param(m, marks=pytest.mark.slow)
    for k, m in enumerate(sorted(CASES))])
def test_liggghts_prints_the_text(message: str) -> None:
    assert run_liggghts(CASES[message]) == message


def in_liggghts_source(text: str) -> bool:
    """True when ``"text"`` occurs in the LIGGGHTS-PUBLIC 3.8.0 source of :data:`MIRROR`."""
    done = subprocess.run(["git", "-C", str(MIRROR), "grep", "-q", "-F", f'"{text}"', "HEAD",
                           "--", "src"], capture_output=True)
    return done.returncode == 0


def regenerate() -> None:
    """Run every deck with LIGGGHTS; store its ERROR texts and the runner's texts by origin."""
    if LIGGGHTS is None or not MIRROR.is_dir():
        raise SystemExit(f"needs liggghts on PATH and its source in {MIRROR}")
    texts = runner_texts()
    ours = sorted(t for t in texts if in_liggghts_source(t))
    cases = {m: {"deck": deck, "liggghts": run_liggghts(deck)} for m, deck in CASES.items()}
    for m, case in cases.items():
        if case["liggghts"] != m:
            print(f"differs: {m!r}: LIGGGHTS printed {case['liggghts']!r}")
    for m in sorted(set(ours) - set(CASES)):
        print(f"no case yet: {m!r}")
    RECORDED.write_text(json.dumps({"liggghts_texts": ours,
                                    "epsd3_texts": sorted(texts - set(ours)),
                                    "cases": cases}, indent=1) + "\n")
    print(f"{len(cases)} cases written to {RECORDED}")


if __name__ == "__main__":
    if sys.argv[1:] != ["--regenerate"]:
        raise SystemExit("usage: python tests/test_liggghts_messages.py --regenerate")
    regenerate()
