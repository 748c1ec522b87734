"""Shared pytest setup: every test is offline; long simulations carry the ``slow`` mark."""
