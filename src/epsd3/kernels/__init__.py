"""Pure NumPy per-contact laws, named by their LIGGGHTS keyword."""
