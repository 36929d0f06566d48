# (filled in by the part's implementation)
