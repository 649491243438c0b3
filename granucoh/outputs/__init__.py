"""The outputs layer: figures, the gallery, ParaView files, animations and the cross-check
decks for LIGGGHTS and LAMMPS. It reads the studies' results and imports nothing from the
user layer (docs/architecture.md "Layers")."""
