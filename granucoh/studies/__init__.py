"""The studies layer: what the commands and the scripts ask of the engine — the escape-velocity
search, sweeps, the detached fraction, mixtures, the paper's reproductions, the cross-checks
and the plugin authors' conformance kit (``granucoh.studies.testing``). It imports the engine
and the core, never the outputs or the user layer (docs/architecture.md "Layers")."""
