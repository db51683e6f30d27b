"""flexarm.dynamics."""
