"""Built-in collision stages."""
