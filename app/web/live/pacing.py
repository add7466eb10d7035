"""Wall-clock pacing of a live simulation, and its real-time factor."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["MAX_CATCH_UP", "Pacing", "RTF_WINDOW"]

MAX_CATCH_UP = 0.5  # s of simulated time one advance may run; beyond it the loop drops time (RTF < 1)
RTF_WINDOW = 2.0  # s of wall time per real-time-factor reading


@dataclass
class Pacing:
    """Speed, play/pause, the simulated time owed, and RTF = simulated s / wall s over the last window."""

    speed: float = 1.0
    playing: bool = True
    budget: float = 0.0
    rtf: float = 0.0
    window_wall: float = 0.0
    window_sim: float = 0.0

    def owed_steps(self, wall: float, dt: float) -> int:
        """Control steps to run for ``wall`` seconds of wall time at this speed (at most MAX_CATCH_UP)."""
        self.budget = min(self.budget + wall * self.speed, MAX_CATCH_UP)
        n = int(self.budget / dt + 1e-9)
        self.budget -= n * dt
        return n

    def measure(self, wall: float, sim: float) -> None:
        self.window_wall += wall
        self.window_sim += sim
        if self.window_wall >= RTF_WINDOW:
            self.rtf = self.window_sim / self.window_wall
            self.window_wall = self.window_sim = 0.0
