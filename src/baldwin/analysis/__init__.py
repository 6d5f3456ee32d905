"""Statistics, the thesis's tables and figures, and the HTML report of a run."""
