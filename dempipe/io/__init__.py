"""Readers of what LAMMPS writes: files in, numpy/pandas out; no analysis here."""
