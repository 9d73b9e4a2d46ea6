"""cloudbake: Harris–Lastra cloud impostors baked from USD on headless OpenGL."""

__version__ = "0.1.0"
