"""One module per pass; each declares its I/O table and options."""
