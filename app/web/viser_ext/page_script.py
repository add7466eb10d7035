"""A script run in one tab's page: a phone's bottom sheet collapsed once, as a tap on its handle would.

On a narrow screen (under Mantine's ``xs`` breakpoint, 576 px) viser shows the panel as a bottom sheet
that opens expanded, up to 60 % of the screen, and has no public call to collapse it (the main panel's
``minimize`` folds a desktop dock, not the sheet). ``collapse_bottom_sheet`` sends viser's
run-JavaScript message to that one tab: it waits for the sheet, and clicks its handle if the sheet is
open. Through viser's public path only (``contract.fast()`` false) it does nothing: the sheet stays open.

Private viser names used here: ``_websock_connection``, ``viser._messages`` (``RunJavascriptMessage``).
"""

from __future__ import annotations

import viser

from . import contract
from .messages import vm

__all__ = ["COLLAPSE_SHEET_JS", "collapse_bottom_sheet"]

PRIVATE = ("_websock_connection", "viser._messages")

# the fixed paper at the bottom edge is the sheet; its first pointer-cursor row, 3.5em high, its handle
COLLAPSE_SHEET_JS = """(() => {
    const attempt = left => {
        if (window.innerWidth > 576) return;  // the desktop layout: no sheet
        const sheet = Array.from(document.querySelectorAll(".mantine-Paper-root")).find(p => {
            const s = getComputedStyle(p);
            return s.position === "fixed" && s.bottom === "0px";
        });
        const handle = sheet && Array.from(sheet.querySelectorAll("div"))
            .find(d => d.style.cursor === "pointer" && d.style.height === "3.5em");
        if (!handle) { if (left > 0) setTimeout(() => attempt(left - 1), 250); return; }
        if (sheet.getBoundingClientRect().height > 2 * handle.getBoundingClientRect().height) handle.click();
    };
    attempt(120);
})();"""


def collapse_bottom_sheet(client: viser.ClientHandle) -> None:
    """Collapse ``client``'s bottom sheet (a phone's panel), once, if it has one and it is open."""
    if contract.fast():
        client._websock_connection.queue_message(vm.RunJavascriptMessage(source=COLLAPSE_SHEET_JS))
