"""Built-in gradient stages."""
