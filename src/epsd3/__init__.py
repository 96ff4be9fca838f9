"""epsd3: a reference implementation of the LIGGGHTS ``rolling_friction epsd3`` model."""

__version__ = "0.1.0"
