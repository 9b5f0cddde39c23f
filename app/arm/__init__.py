"""The lecture's mathematics in plain numpy (seed 000 §2-§4, seed 001 ch. 2-5).

This package imports numpy and scipy only: it is the readable implementation
a student puts next to the notes. The fast engine (Pinocchio) and the plant
(MuJoCo) are checked against it in the tests.
"""

from app.arm.robot import Drive, Link, Robot

__all__ = ["Drive", "Link", "Robot"]
