"""Built-in kernel stages."""
