"""``lilo bench``: episodes of the benchmark tasks in parallel workers, resumable results, Table 1."""
