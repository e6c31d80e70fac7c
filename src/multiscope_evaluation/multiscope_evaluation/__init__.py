"""The paper's experiments (Sec. V-VI) as a benchmark: trials, task success, statistics, BENCHMARKS.md."""
