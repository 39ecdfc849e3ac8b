"""Built-in wall-friction stages."""
