"""View directions, layouts, cameras, error metrics: pure maths, no GL (README, "Commands")."""
