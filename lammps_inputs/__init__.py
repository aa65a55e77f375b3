"""lammps_inputs package."""
