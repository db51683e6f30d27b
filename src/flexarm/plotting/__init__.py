"""flexarm.plotting."""
