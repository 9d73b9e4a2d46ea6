"""The `cloudbake` command line: a thin click front end over the cloudbake library."""
