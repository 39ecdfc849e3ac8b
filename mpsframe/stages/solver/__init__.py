"""Built-in solver stages."""
