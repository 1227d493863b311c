"""Shipped example boats, hulls and scenarios (package data)."""
