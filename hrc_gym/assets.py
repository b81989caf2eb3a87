"""Locate the MJCF assets shipped with hrc_gym.

In a source checkout the assets live in the top-level ``envs_assets/`` folder; in
an installed wheel the same files are packaged as ``hrc_gym.envs_assets``
(see ``pyproject.toml``). Both are found without any network access.
"""
from __future__ import annotations

from pathlib import Path

ROBOT_XML = "ur5e.xml"
SCENE_XML = "scene.xml"


def assets_dir() -> Path:
    """Return the folder that holds ``ur5e.xml`` and ``scene.xml``."""
    here = Path(__file__).resolve().parent
    packaged = here / "envs_assets"  # installed wheel: hrc_gym/envs_assets/
    if (packaged / ROBOT_XML).is_file():
        return packaged
    source = here.parent / "envs_assets"  # source checkout / editable install
    if (source / ROBOT_XML).is_file():
        return source
    raise FileNotFoundError(
        f"hrc_gym assets not found (looked in {packaged} and {source}); reinstall hrc_gym"
    )


def asset_path(name: str) -> Path:
    """Absolute path of the asset file ``name`` (e.g. ``"ur5e.xml"``)."""
    path = assets_dir() / name
    if not path.is_file():
        available = sorted(p.name for p in assets_dir().glob("*.xml"))
        raise FileNotFoundError(f"no asset named {name!r}; available: {available}")
    return path
