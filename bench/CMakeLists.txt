# Benchmarks are added with the code they measure.
