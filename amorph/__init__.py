"""amorph: one policy for robots of many shapes, trained with JAX and MJX."""
