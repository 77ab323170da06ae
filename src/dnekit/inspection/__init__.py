"""Layer 4, inspection: what a mesh file is before it is measured (`check`), and what each
metric counted on it (per-face `layers`, ariaDNE's `energies`, the 3D `view` and the `maps`).
Imports metrics and below, never prep."""
