"""Potentials, grid maps, gradient descent and path-image vector fields: arrays in, arrays out."""
