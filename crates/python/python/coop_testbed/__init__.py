"""Two cooperating COMAU SMART-3 S arms holding one object (F. Caccavale's thesis, 1997).

The testbed's Rust crates from Python: arm models, the kinetostatics of ch. 2, the runs of the
thesis scenarios with NumPy arrays back, the sweeps, and control laws written in Python.

    >>> import coop_testbed as ct
    >>> sc = ct.Scenario.load("compress-5mm")
    >>> r = sc.run("joint-a05-compliant", plant="reference", duration=2.0)
    >>> r.summary["steady_state"]["internal_force_planar"]
    >>> r.signals["h_int_planar"][:, 0]          # f_int,x over time (compression negative)

Conventions: arrays of two are ``(arm 1, arm 2)`` (arm 1 the 6-axis robot, arm 2 the 7-axis
one); wrenches are ``[f; mu]``, what the end effector exerts on the object; the planar frame
is ``x = +y_W, y = +z_W``; ``h_int = V† h``, compression negative.
"""

from . import _native
from ._native import *  # noqa: F403  (the names of _native.__all__)

__all__ = list(_native.__all__)
