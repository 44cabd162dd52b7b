"""The data folders that ship with the executive (recipes, scenes), found from
the repository root so every command and tool reads the same copies."""

from __future__ import annotations

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
RECIPES_DIR = REPO_ROOT / "recipes"
SCENES_DIR = REPO_ROOT / "scenes"
