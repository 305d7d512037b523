"""Reports on results: paired algorithm comparisons (and, later, HTML reports and trends)."""
