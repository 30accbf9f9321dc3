"""Concrete structural models: the paper's spring-mass chain and planar crane."""
