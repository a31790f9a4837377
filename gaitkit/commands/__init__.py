"""One module per ``gaitkit`` command; each exposes ``command``."""
