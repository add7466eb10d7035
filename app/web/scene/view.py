"""Where a session draws: one browser tab (per-tab mode) or every tab at once (``--shared``)."""

from __future__ import annotations

from collections.abc import Callable
from contextlib import AbstractContextManager
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np
import viser

from ..viser_ext import contract
from ..viser_ext.pose_wire import WAKEUPS

__all__ = [
    "CameraAim",
    "TOP_DOWN_MIN",
    "VIEW_3D",
    "VIEW_3D_DISTANCE",
    "View",
    "aim_camera",
    "camera_target",
    "is_top_down",
]


@dataclass(frozen=True)
class View:
    """The GUI and scene APIs a session writes to, the clients that see them, their atomic batch, and
    ``flush``: send what is queued now (viser otherwise waits up to 1/60 s after its last send, to batch)."""

    gui: viser.GuiApi
    scene: viser.SceneApi
    atomic: Callable[[], AbstractContextManager]
    clients: Callable[[], list[viser.ClientHandle]]
    flush: Callable[[], None]

    @classmethod
    def of_client(cls, client: viser.ClientHandle) -> View:
        return cls(client.gui, client.scene, client.atomic, lambda: [client], client.flush)

    @classmethod
    def of_server(cls, server: viser.ViserServer) -> View:
        clients = lambda: list(server.get_clients().values())  # noqa: E731
        return cls(server.gui, server.scene, server.atomic, clients, server.flush)

    def waking_later(self, later) -> View:
        """This view with its atomic batch's wake-up of viser's loop left to ``later`` (``pose_wire.WAKEUPS``:
        one for several tabs' frames); ``flush`` wakes it at once for this view's frame alone (the others
        noted meanwhile keep their later wake-up, so an input's frame is not sent behind them)."""
        if not contract.fast():  # viser's own atomic block and flush (the public path)
            return self
        scene, flush = self.scene, self.flush

        def flush_now() -> None:
            WAKEUPS.wake_now(scene)
            flush()

        return replace(self, atomic=lambda: WAKEUPS.atomic(scene, later), flush=flush_now)

    def notify(self, title: str, body: str, color: str = "red") -> None:
        for client in self.clients():
            client.add_notification(title, body, auto_close_seconds=8.0, color=color)


class CameraAim(NamedTuple):
    """Where the camera sits and what it looks at, world frame, m (+z up)."""

    position: tuple[float, float, float]
    look_at: tuple[float, float, float]


VIEW_3D = (0.62, -1.0, 0.5)  # a 3-D arm is seen from the front right and above, along this direction
VIEW_3D_DISTANCE = 1.1  # m from the look-at point, in arm reaches


def camera_target(x0, reach: float) -> CameraAim:
    """The opening camera for an arm whose end-point starts at ``x0`` (2 or 3 floats): a planar arm
    top-down over the middle of the arm (a hair off vertical so the orbit controls keep +y up); a
    3-D one obliquely at the middle of base and hand."""
    if len(x0) == 3:
        look = np.array((0.5 * x0[0], 0.5 * x0[1], 0.5 * x0[2]))
        direction = np.array(VIEW_3D) / np.linalg.norm(VIEW_3D)
        position = look + VIEW_3D_DISTANCE * reach * direction
        return CameraAim(tuple(position.tolist()), tuple(look.tolist()))
    cx, cy, height = 0.5 * x0[0] + 0.15, 0.5 * x0[1], 1.25 * reach
    return CameraAim((cx, cy - 0.02 * height, height), (cx, cy, 0.0))


def aim_camera(client: viser.ClientHandle, aim: CameraAim) -> None:
    client.camera.up_direction = (0.0, 0.0, 1.0)
    client.camera.position = aim.position
    client.camera.look_at = aim.look_at


TOP_DOWN_MIN = 0.995  # |cos| of the view direction to -z beyond which the camera counts as top-down


def is_top_down(client: viser.ClientHandle) -> bool:
    """The camera looks (nearly) straight down at the floor."""
    cam = client.camera
    view = np.asarray(cam.look_at, float) - np.asarray(cam.position, float)
    distance = float(np.linalg.norm(view))
    return bool(np.all(np.isfinite(view))) and distance > 0.0 and -view[2] / distance >= TOP_DOWN_MIN
