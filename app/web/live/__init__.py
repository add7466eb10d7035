"""The live simulation: worker processes, the physics link, the frame scheduler and pacing (no viser)."""
