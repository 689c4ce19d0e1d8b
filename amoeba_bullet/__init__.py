"""amoeba-bullet: PyBullet simulation of the shape-shifting rescue robot AMOEBA-I.

Layers (imports go one way only):

* :mod:`planner` (separate package, pure numpy) decides where to go and in which shape;
* :mod:`amoeba_bullet` is the physical world: robot model and actuation, scenes, the
  laser scanner, point clouds, the sense-plan-act loop, batch runs, CLI and figures.
"""

__version__ = "0.1.0"
