"""View directions, layouts, cameras and error metrics: pure maths, no GL (spec/impostors.md)."""
