"""Rendering DOT text (the dispatcher's ``/rosplan_plan_dispatcher/plan_graph``) with graphviz's ``dot``.

``render_dot(dot_text, "graph.png")`` writes a PNG; ``dot_to_rgb(dot_text)`` returns the pixels.
``dot`` runs as a subprocess without a shell and with a timeout; it is installed by ``make bootstrap``
(Debian package graphviz).
"""
from __future__ import annotations

import io
import os
import shutil
import subprocess
from typing import Optional

import numpy as np

from agile_cell.viz.errors import RenderError

DEFAULT_DOT_TIMEOUT_S = 20.0


def _dot_png(dot_text: str, timeout_s: float, dot_binary: str) -> bytes:
    binary = shutil.which(dot_binary)
    if binary is None:
        raise RenderError(f"graphviz '{dot_binary}' not found on PATH [hint: make bootstrap installs graphviz]")
    try:
        result = subprocess.run([binary, "-Tpng"], input=dot_text.encode("utf-8"), capture_output=True,
                                timeout=timeout_s, check=False)
    except subprocess.TimeoutExpired:
        raise RenderError(f"dot did not finish within {timeout_s:g} s") from None
    except OSError as error:
        raise RenderError(f"cannot run {binary}: {error}") from None
    if result.returncode != 0 or not result.stdout:
        message = result.stderr.decode("utf-8", "replace").strip().splitlines()
        raise RenderError(f"dot failed (exit status {result.returncode}): {message[0] if message else 'no output'}")
    return result.stdout


def render_dot(dot_text: str, out_png: str, timeout_s: float = DEFAULT_DOT_TIMEOUT_S,
               dot_binary: str = "dot") -> str:
    """Render ``dot_text`` to the PNG file ``out_png`` (written atomically); returns its path.

    Raises:
        RenderError: dot missing, failing (bad DOT), too slow, or the file cannot be written.
    """
    png = _dot_png(dot_text, timeout_s, dot_binary)
    temporary = f"{out_png}.tmp{os.getpid()}"
    try:
        with open(temporary, "wb") as handle:
            handle.write(png)
        os.replace(temporary, out_png)
    except OSError as error:
        raise RenderError(f"cannot write {out_png}: {error.strerror or error}") from None
    return os.path.abspath(out_png)


def dot_to_rgb(dot_text: str, timeout_s: float = DEFAULT_DOT_TIMEOUT_S, dot_binary: str = "dot",
               max_pixels: Optional[int] = 16_000_000) -> np.ndarray:
    """The rendered graph as an (height, width, 3) uint8 array (white background)."""
    from matplotlib import image

    pixels = image.imread(io.BytesIO(_dot_png(dot_text, timeout_s, dot_binary)), format="png")
    if pixels.dtype != np.uint8:
        pixels = np.clip(pixels * 255.0 + 0.5, 0, 255).astype(np.uint8)
    if pixels.ndim == 2:
        pixels = np.stack([pixels] * 3, axis=-1)
    if pixels.shape[2] == 4:  # composite on white
        alpha = pixels[:, :, 3:4].astype(np.float32) / 255.0
        pixels = (pixels[:, :, :3] * alpha + 255.0 * (1.0 - alpha)).astype(np.uint8)
    if max_pixels is not None and pixels.shape[0] * pixels.shape[1] > max_pixels:
        step = int(np.ceil(np.sqrt(pixels.shape[0] * pixels.shape[1] / max_pixels)))
        pixels = pixels[::step, ::step]
    return np.ascontiguousarray(pixels[:, :, :3])
