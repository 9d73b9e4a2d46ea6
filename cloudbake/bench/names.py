"""The names of `cloudbake bench`'s benchmarks, without importing them (the CLI offers them
as choices as it starts); bench/run.py's registry holds a runner for each, in this order."""

BENCHMARK_NAMES = ("light-pass", "bake", "scale", "accuracy", "sixway", "many", "view", "flight")
