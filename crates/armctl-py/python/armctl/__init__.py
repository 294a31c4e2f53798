"""armctl: motion control for robot manipulators.

SI units throughout: m, rad, s, kg, N·m.
"""

from armctl import _native
from armctl._native import *  # noqa: F401,F403

__version__ = _native.__version__
