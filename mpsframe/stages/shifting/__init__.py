"""Built-in particle shifting stages."""
