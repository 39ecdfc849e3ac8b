"""The base of every model a config's keys are read into (the scene file's sections, the
report section, a stage's and a sink's parameters)."""
from __future__ import annotations

from pydantic import BaseModel, ConfigDict


class Strict(BaseModel):
    """Unknown keys are errors, and no number may be inf or nan."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
