"""Geometry descriptions shared by the fluid mesh and the DEM walls (one source for both)."""
