"""Side-by-side benchmarks (issue 7): each claim is a ratio measured in one run."""
