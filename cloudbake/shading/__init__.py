"""The Harris–Lastra cloud model: light pass, eye pass, phase functions (Harris & Lastra 2001)."""
