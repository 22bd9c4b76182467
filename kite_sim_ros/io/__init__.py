"""io layer (see DESIGN.md §1)."""
