"""Path planning for a shape-shifting robot (pure numpy, never imports pybullet)."""
