"""The core layer's value objects and helpers: materials and pairs, the Bond number and the
cohesion parameters it gives, the result objects, the conventions of other codes, errors,
input checks and progress reports. Imports nothing above it (docs/architecture.md "Layers");
the laws (``granucoh.laws``) and the model's vectors (``granucoh.model``) sit in this layer
too."""
