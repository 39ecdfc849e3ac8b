"""Built-in free surface stages."""
