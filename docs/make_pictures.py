"""Regenerate the README's pictures under docs/ by rerunning the paper's scenario 2
(cut the onion; abort once the knife is picked up, on the way to the onion).

    python docs/make_pictures.py          # tree picture + camera pair (headless)
    python docs/make_pictures.py --gui    # also the pybullet GUI window (Xvfb if no display)

Writes, each a small PNG (< 150 KB, so the repository stays light):

- docs/tree-cleanup-inserted.png: the behaviour tree when the cleanup built
  from the plan has just been inserted (Graphviz, statuses as colours);
- docs/kitchen-abort.png, docs/kitchen-end.png: the simulator's camera
  (TinyRenderer, no display needed) when the abort lands and at the end;
- docs/kitchen-gui.png (with --gui): a screenshot of the real pybullet GUI
  window (p.GUI, OpenGL) at the moment the abort lands.

Needs Graphviz's `dot`; ImageMagick (`convert`, `import`) shrinks the tree
picture and takes the GUI screenshot, Xvfb (`xvfb-run`) gives the GUI a
screen on a machine without one (xauth and Mesa's software OpenGL with it):
`apt-get install -y graphviz imagemagick xvfb xauth libgl1-mesa-dri`.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
SCENARIO = ROOT / "recipes" / "paper_cut_onion.yaml"
MAX_BYTES = 150_000
CAMERA_SIZE = (800, 560)
# The room from above the table: the cabinet where the knife is picked up, the
# counter with the onion and the fridge it goes into, and the robot between them.
CAMERA = {"target": [-0.6, 0.6, 0.4], "distance": 9.0, "yaw": 90.0, "pitch": -52.0}
GUI_SCREEN = "1024x768x24"  # pybullet's default window size: the screenshot is the window


def _project() -> None:
    """Import this checkout's packages, not whichever one is installed."""
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))


def _imagemagick() -> str | None:
    """The real ImageMagick `convert` (some machines have a stand-in of that name)."""
    convert = shutil.which("convert")
    if convert is None:
        return None
    try:
        version = subprocess.run(
            [convert, "-version"], capture_output=True, text=True, timeout=20
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    return convert if "ImageMagick" in version else None


def shrink_png(source: Path, target: Path, colours: int = 32, width: int | None = None) -> Path:
    """Copy `source` to `target` as a palette PNG (no dithering: flat fills stay
    flat), optionally scaled to `width`; a plain copy without ImageMagick."""
    convert = _imagemagick()
    target.parent.mkdir(parents=True, exist_ok=True)
    if convert is None:
        shutil.copyfile(source, target)
        return target
    resize = ["-resize", f"{width}x"] if width else []
    subprocess.run(
        [
            convert,
            str(source),
            *resize,
            "-strip",
            "+dither",
            "-colors",
            str(colours),
            f"PNG8:{target}",
        ],
        check=True,
        capture_output=True,
        timeout=60,
    )
    return target


def _check_size(path: Path) -> None:
    size = path.stat().st_size
    flag = "" if size < MAX_BYTES else f"  <-- over {MAX_BYTES // 1000} KB"
    shown = path.relative_to(ROOT) if path.is_relative_to(ROOT) else path
    print(f"{shown}: {size / 1000:.1f} KB{flag}")


class _Moments:
    """A RunView that also takes camera pictures when the abort lands and at the
    end, at a higher resolution than the runner's --snapshots ones."""

    def __init__(self, out: Path, gui_shot: Path | None = None) -> None:
        from executive.views.run_view import PlainView

        self.plain = PlainView(print)
        self.out = out
        self.gui_shot = gui_shot
        self.kitchen: Any = None
        self.taken: set[str] = set()

    def on_kitchen(self, kitchen: Any) -> None:
        self.kitchen = kitchen
        if kitchen.gui:  # the window looks from where the camera pictures do
            # (the GUI's own lens is wider: come closer to frame the same corner)
            kitchen.client.resetDebugVisualizerCamera(
                CAMERA["distance"] * 0.75, CAMERA["yaw"], CAMERA["pitch"], CAMERA["target"]
            )

    def start(self, root: Any, ctx: Any) -> None:
        self.plain.start(root, ctx)

    def tick(self, root: Any, ctx: Any) -> None:
        if "abort" not in self.taken and any(e == "abort landed" for _, e in ctx.events):
            self.taken.add("abort")
            self._camera("kitchen-abort.png")
            if self.gui_shot is not None:
                _screenshot(self.gui_shot)

    def line(self, text: str) -> None:
        if not text.startswith("── tree at "):
            self.plain.line(text)

    def stop(self) -> None:
        # the runner calls stop() before it closes the kitchen: the end is still there
        if "end" not in self.taken and self.kitchen is not None:
            self.taken.add("end")
            self._camera("kitchen-end.png")
        self.plain.stop()

    def _camera(self, name: str) -> None:
        """TinyRenderer (the renderer --snapshots uses; no display needed)."""
        import pybullet as p

        from sim.camera import _as_bytes
        from sim.kitchen import write_png

        width, height = CAMERA_SIZE
        view = p.computeViewMatrixFromYawPitchRoll(
            CAMERA["target"], CAMERA["distance"], CAMERA["yaw"], CAMERA["pitch"], 0.0, 2
        )
        projection = p.computeProjectionMatrixFOV(50.0, width / height, 0.1, 50.0)
        w, h, rgba, _, _ = self.kitchen.client.getCameraImage(
            width,
            height,
            viewMatrix=view,
            projectionMatrix=projection,
            renderer=p.ER_TINY_RENDERER,
            shadow=0,
        )
        raw = _as_bytes(rgba, w * h * 4)
        rgb = bytearray(w * h * 3)
        for channel in range(3):
            rgb[channel::3] = raw[channel::4]
        write_png(self.out / name, w, h, bytes(rgb))


def _screenshot(target: Path) -> None:
    """The whole X screen (which is the pybullet window: see GUI_SCREEN)."""
    grab = shutil.which("import")
    if grab is None:
        raise SystemExit(
            "the GUI screenshot needs ImageMagick's `import`: apt-get install -y imagemagick"
        )
    subprocess.run(
        [grab, "-window", "root", str(target)], check=True, capture_output=True, timeout=60
    )


def make_headless(out: Path) -> None:
    """Scenario 2 without a window: the tree picture and the camera pair."""
    _project()
    from executive.inputs.recipe import load_recipe
    from executive.runner import RunOptions, run_recipe

    if shutil.which("dot") is None:
        raise SystemExit("the tree picture needs Graphviz's dot: apt-get install -y graphviz")
    with tempfile.TemporaryDirectory(prefix="pictures-") as tmp:
        snaps = Path(tmp) / "snaps"
        raw = Path(tmp) / "raw"
        raw.mkdir()
        moments = _Moments(raw)
        result = run_recipe(
            load_recipe(SCENARIO),
            RunOptions(
                snapshots=snaps,
                keyboard=False,
                signals=False,
                view=moments,
                on_kitchen=moments.on_kitchen,
            ),
        )
        if not result.report["safe"]:
            raise SystemExit("scenario 2 did not end safe; not updating the pictures")
        tree = shrink_png(snaps / "04-cleanup-inserted.png", out / "tree-cleanup-inserted.png")
        _check_size(tree)
        for name in ("kitchen-abort.png", "kitchen-end.png"):
            picture = shrink_png(raw / name, out / name, colours=128)
            _check_size(picture)


def make_gui(out: Path) -> None:
    """Scenario 2 in the pybullet GUI (real time), screenshot when the abort lands.
    Without a display, runs itself again under Xvfb."""
    if not os.environ.get("DISPLAY"):
        xvfb = shutil.which("xvfb-run")
        if xvfb is None:
            raise SystemExit(
                "no display and no xvfb-run: apt-get install -y xvfb xauth libgl1-mesa-dri"
            )
        command = [
            xvfb,
            "-a",
            "-s",
            f"-screen 0 {GUI_SCREEN}",
            sys.executable,
            str(Path(__file__).resolve()),
            "--gui-only",
            "--out",
            str(out),
        ]
        subprocess.run(command, check=True, timeout=600)
        return
    _project()
    from executive.inputs.recipe import load_recipe
    from executive.runner import RunOptions, run_recipe

    with tempfile.TemporaryDirectory(prefix="gui-") as tmp:
        shot = Path(tmp) / "gui.png"
        moments = _Moments(Path(tmp), gui_shot=shot)
        run_recipe(
            load_recipe(SCENARIO),
            RunOptions(
                gui=True, keyboard=False, signals=False, view=moments, on_kitchen=moments.on_kitchen
            ),
        )
        if not shot.is_file():
            raise SystemExit("the abort never landed: no GUI screenshot")
        picture = shrink_png(shot, out / "kitchen-gui.png", colours=96, width=800)
        _check_size(picture)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=DOCS, help="default: docs/")
    parser.add_argument("--gui", action="store_true", help="also the pybullet GUI screenshot")
    parser.add_argument("--gui-only", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    if not args.gui_only:
        make_headless(args.out)
    if args.gui or args.gui_only:
        make_gui(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
