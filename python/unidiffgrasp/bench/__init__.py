"""Benchmarks that judge the planner on procedural scenes with ground truth."""
