"""mpsframe: a config-driven modified-MPS particle simulator for free-surface flow."""
__version__ = "0.1.0"
