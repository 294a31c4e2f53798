"""armctl: motion control for robot manipulators."""

from armctl._native import __version__

__all__ = ["__version__"]
