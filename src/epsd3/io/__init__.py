"""Readers and writers of LIGGGHTS text formats."""
