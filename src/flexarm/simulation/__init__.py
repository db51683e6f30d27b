"""flexarm.simulation."""
