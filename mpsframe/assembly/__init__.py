"""Binds a validated config and the chosen stages into one runnable step."""
