"""Directions, layouts, cameras, error metrics: pure maths, no GL (README, "`bake` options")."""
