"""flexarm.cli."""
