"""Analysis of results: metrics, comparisons, reports and parameter sweeps."""
