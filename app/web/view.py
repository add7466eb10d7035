"""Where a session draws: one browser tab (per-tab mode) or every tab at once (``--shared``)."""

from __future__ import annotations

from collections.abc import Callable
from contextlib import AbstractContextManager
from dataclasses import dataclass

import numpy as np
import viser


@dataclass(frozen=True)
class View:
    """The GUI and scene APIs a session writes to, the clients that see them, and their atomic batch."""

    gui: viser.GuiApi
    scene: viser.SceneApi
    atomic: Callable[[], AbstractContextManager]
    clients: Callable[[], list[viser.ClientHandle]]

    @classmethod
    def of_client(cls, client: viser.ClientHandle) -> View:
        return cls(client.gui, client.scene, client.atomic, lambda: [client])

    @classmethod
    def of_server(cls, server: viser.ViserServer) -> View:
        return cls(server.gui, server.scene, server.atomic, lambda: list(server.get_clients().values()))

    def notify(self, title: str, body: str, color: str = "red") -> None:
        for client in self.clients():
            client.add_notification(title, body, auto_close_seconds=8.0, color=color)


def aim_camera(client: viser.ClientHandle, center: tuple[float, float], height: float) -> None:
    """Top-down view of the arm's plane (a hair off vertical so the orbit controls keep +y up)."""
    client.camera.up_direction = (0.0, 0.0, 1.0)
    client.camera.position = (center[0], center[1] - 0.02 * height, height)
    client.camera.look_at = (center[0], center[1], 0.0)


TOP_DOWN_MIN = 0.995  # |cos| of the view direction to -z beyond which the camera counts as top-down


def is_top_down(client: viser.ClientHandle) -> bool:
    """The camera looks (nearly) straight down at the floor."""
    cam = client.camera
    view = np.asarray(cam.look_at, float) - np.asarray(cam.position, float)
    distance = float(np.linalg.norm(view))
    return bool(np.all(np.isfinite(view))) and distance > 0.0 and -view[2] / distance >= TOP_DOWN_MIN
