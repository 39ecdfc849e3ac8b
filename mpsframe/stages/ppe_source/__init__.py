"""Built-in ppe source stages."""
