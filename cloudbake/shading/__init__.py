"""The Harris–Lastra cloud model: light pass, eye pass, phase functions (spec/shading.md)."""
