"""See a lifetime: traces, a self-contained replay page and a static timeline plot."""
