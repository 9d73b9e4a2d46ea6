"""OpenGL plumbing: the one place a context is made, shader sources, float render targets."""
