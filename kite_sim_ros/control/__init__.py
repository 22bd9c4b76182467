"""control layer (see DESIGN.md §1)."""
