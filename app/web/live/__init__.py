"""The live simulation: physics workers, their typed link, the frame scheduler, pacing and load (no viser)."""
