"""paper_figures: placeholder, built by its own issue."""
