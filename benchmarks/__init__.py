"""Side-by-side timings of volvis-edu against its peers (not run as tests; see README)."""
