"""Scene files: pydantic models and YAML loading (pure data, no numerics)."""
from mpsframe.config.loader import ConfigError, apply_overrides, load_config, read_yaml
from mpsframe.config.models import Config

__all__ = ["Config", "ConfigError", "apply_overrides", "load_config", "read_yaml"]
