"""Genome layout, GA operators and the campaign loop."""
