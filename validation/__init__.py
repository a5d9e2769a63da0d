"""validation: placeholder, built by its own issue."""
