"""A matplotlib Figure that shows inline in Jupyter (``_repr_png_``), made without pyplot."""

from __future__ import annotations

__all__ = ["inline"]


def inline(fig):
    """A Figure made without pyplot shows inline in Jupyter whether or not pyplot was ever imported."""

    def png() -> bytes:
        import io

        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", bbox_inches="tight", pad_inches=0.08)
        return buffer.getvalue()

    fig._repr_png_ = png
    return fig
