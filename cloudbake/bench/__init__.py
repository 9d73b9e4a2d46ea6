"""Benchmarks: every figure is a ratio measured in one run on one machine (README, "Benchmarks")."""
