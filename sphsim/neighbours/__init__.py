"""Neighbour search. Knows nothing of physics: positions in, particle ranges out."""
