"""The command words and styles of LIGGGHTS 3.8.0.

:data:`COMMANDS` are the words ``Input::execute_command`` runs (its own and the
``CommandStyle`` classes); :data:`STYLES` the atom, pair, fix, compute, region and dump styles
compiled into the Debian binary (``liggghts -h``), which wins where the 3.8.0 source registers
more.
"""

from __future__ import annotations

__all__ = ["COMMANDS", "STYLES"]


#: Commands dispatched by ``Input::execute_command`` itself.
_BUILTIN = frozenset({
    # input control
    "clear", "echo", "if", "include", "jump", "label", "log", "next", "partition", "print",
    "quit", "shell", "variable",
    # setup and output
    "angle_coeff", "angle_style", "atom_modify", "atom_style", "bond_coeff", "bond_style",
    "boundary", "box", "communicate", "compute", "compute_modify", "dielectric",
    "dihedral_coeff", "dihedral_style", "dimension", "dump", "dump_modify", "fix",
    "fix_modify", "force_dt_reset", "group", "improper_coeff", "improper_style",
    "kspace_modify", "kspace_style", "lattice", "mass", "min_modify", "min_style", "neighbor",
    "newton", "package", "pair_coeff", "pair_modify", "pair_style", "pair_write",
    "processors", "region", "reset_timestep", "restart", "run_style", "soft_particles",
    "hard_particles", "write_restart_on_signal", "special_bonds", "suffix", "thermo",
    "thermo_modify", "thermo_style", "thermo_log", "timestep", "uncompute", "undump",
    "unfix", "units", "modify_timing",
})


#: ``CommandStyle`` classes (source and binary agree).
_COMMAND_STYLES = frozenset({
    "change_box", "create_atoms", "create_box", "delete_atoms", "delete_bonds",
    "displace_atoms", "info", "minimize", "neigh_modify", "read_data", "read_dump",
    "read_restart", "replicate", "rotate", "run", "run_time", "set", "velocity", "write_data",
    "write_dump", "write_restart",
})


#: Every command word LIGGGHTS 3.8.0 executes.
COMMANDS: frozenset[str] = _BUILTIN | _COMMAND_STYLES


#: Styles compiled into the Debian binary (``liggghts -h``). The 3.8.0 source also registers
#: fix couple/pascal, nve/superquadric, particletemplate/superquadric and poems, compute
#: erotate/superquadric and voronoi/atom, and atom styles bond, granular_superquadric and
#: superquadric (packages the Debian build leaves out); the binary refuses all of them
#: ("Invalid ... style"). The upper-case internal fixes (MINIMIZE, READ_RESTART, RESPA,
#: STORE) are compiled in but not listed by ``-h``; the binary creates them when asked.
STYLES: dict[str, frozenset[str]] = {
    "atom": frozenset({
        "atomic", "charge", "ellipsoid", "full", "hybrid", "line", "molecular", "sph",
        "sph/var", "sphere", "granular", "tri",
    }),
    "pair": frozenset({
        "gran", "bubble", "gran_bubble", "hybrid", "hybrid/overlay", "line/lj", "soft",
        "sph/artVisc/tensCorr",
    }),
    "fix": frozenset({
        "MINIMIZE", "READ_RESTART", "RESPA", "STORE",
        "adapt", "addforce", "ave/atom", "ave/correlate", "ave/euler", "ave/euler/stress",
        "ave/histo", "ave/spatial", "ave/time", "aveforce", "box/relax", "buoyancy",
        "couple/cfd", "couple/cfd/convection", "couple/cfd/radiation",
        "couple/cfd/convectiveImpl", "couple/cfd/speciesConvection", "couple/cfd/force",
        "couple/cfd/dragforce", "couple/cfd/force/implicit", "check/timestep/gran",
        "check/timestep/sph", "contacthistory", "contacthistory/mesh", "contactproperty/atom",
        "contactproperty/atom/wall", "continuum/weighted", "deform", "deform/check",
        "diam/max", "drag", "dt/reset", "efield", "enforce2d", "external",
        "fiber/spring/simple", "freeze", "gravity", "heat/gran/conduction", "heat/gran",
        "insert/pack", "insert/rate/region", "insert/stream", "couple/lb/onetoone",
        "lineforce", "massflow/mesh", "massflow/mesh/sieve", "mesh/surface",
        "mesh/surface/planar", "momentum", "move", "move/mesh", "move/mesh/gran",
        "move/mesh/file", "multicontact/halfspace", "multisphere", "multisphere/nointegration",
        "concave", "multisphere/break", "neighlist/mesh", "nve", "nve/asphere",
        "nve/asphere/noforce", "nve/limit", "nve/line", "nve/noforce", "nve/sph",
        "nve/sph/stationary", "nve/sphere", "particledistribution/discrete",
        "particledistribution/discrete/numberbased", "particledistribution/discrete/massbased",
        "planeforce", "print", "property/atom", "property/atom/timetracer",
        "property/atom/regiontracer/time", "property/atom/tracer",
        "property/atom/tracer/stream", "property/global", "custom_property/global",
        "property/atomtype", "property/atomtypepair", "region/variable", "rigid",
        "transportequation/scalar", "setforce", "sph/density/continuity", "sph/density/corr",
        "sph/density/summation", "sph/pressure", "spring", "spring/rg", "spring/self",
        "store/force", "store/state", "particletemplate/multiplespheres",
        "particletemplate/multisphere", "particletemplate/sphere", "viscous", "wall/gran",
        "wall/region", "wall/region/sph", "wall/sph",
    }),
    "compute": frozenset({
        "atom/molecule", "bond/local", "centro/atom", "cluster/atom", "cna/atom", "com",
        "com/molecule", "contact/atom", "contact/atom/gran", "coord/atom", "displace/atom",
        "erotate", "erotate/asphere", "erotate/multisphere", "erotate/sphere",
        "erotate/sphere/atom", "group/group", "gyration", "gyration/molecule",
        "inertia/molecule", "ke", "ke/atom", "ke/multisphere", "msd", "msd/molecule",
        "nparticles/tracer/region", "pair/gran/local", "wall/gran/local", "pe", "pe/atom",
        "pressure", "property/atom", "property/local", "property/molecule", "rdf", "reduce",
        "reduce/sph", "reduce/region", "rigid", "multisphere", "multisphere/single", "slice",
        "stress/atom", "temp",
    }),
    "region": frozenset({
        "block", "cone", "cylinder", "intersect", "mesh/tet", "plane", "prism", "sphere",
        "union", "wedge",
    }),
    # LIGGGHTS 3.8.0 has no ``dump atom`` (nor ``dcd``, ``xtc``, ``cfg``): "Invalid dump style".
    "dump": frozenset({
        "atom/vtk", "custom", "custom/vtk", "custom/vtm", "decomposition/vtk", "euler/vtk",
        "image", "local", "local/gran/vtk", "mesh/stl", "stl", "mesh/vtk", "mesh/gran/VTK",
        "mesh/vtm", "movie", "xyz",
    }),
}
