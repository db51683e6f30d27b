"""flexarm.io."""
