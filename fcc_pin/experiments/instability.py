"""The chattering threshold shared by the studies and the stability search."""

__all__ = ["CHATTER_LIMIT"]

CHATTER_LIMIT = 20.0
"""A run whose mean|Δu| exceeds this multiple of TDC's (any joint) counts as unstable."""
