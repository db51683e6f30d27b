"""flexarm.study."""
