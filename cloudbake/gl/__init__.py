"""OpenGL plumbing: the one place a context is made, and shader loading."""
