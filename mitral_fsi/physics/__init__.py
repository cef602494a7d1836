"""One module per physics: its function spaces, unknowns, residual blocks, boundary conditions, outputs."""
