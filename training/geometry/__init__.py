"""Pure geometry over numpy arrays: tet meshes, differential operators, mesh checks."""
