"""reducedbasis."""
