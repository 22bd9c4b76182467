"""ros layer (see DESIGN.md §1)."""
