"""PyTorch architectures, their registry and the physics losses (see DESIGN.md §5–6)."""
