"""flexarm.validation."""
