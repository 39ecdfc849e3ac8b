"""Built-in stage implementations, one folder per stage kind, one file per method."""
