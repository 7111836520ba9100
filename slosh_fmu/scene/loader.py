"""Scenes from TOML files: the shipped ones by name, any other by path."""

from __future__ import annotations

import tomllib
from pathlib import Path

from ..errors import ParameterError
from .model import Body, Liquid, Output, Scene, SPHSettings, Tank, build_section

SCENE_DIR = Path(__file__).with_name("scenes")

def scene_from_dict(d: dict) -> Scene:
    """Build a :class:`Scene` from the parsed TOML tables."""
    allowed = {"scene", "tank", "liquid", "sph", "motion", "body", "output"}
    unknown = sorted(set(d) - allowed)
    if unknown:
        raise ParameterError(f"scene has unknown table(s) {unknown}; allowed tables are {sorted(allowed)}")
    for req in ("scene", "tank", "liquid", "sph"):
        if req not in d:
            raise ParameterError(f"scene lacks the required table [{req}]")
    head = dict(d["scene"])
    name = head.pop("name", "unnamed")
    duration = head.pop("duration", None)
    if duration is None:
        raise ParameterError("[scene] lacks 'duration' (s)")
    description = head.pop("description", "")
    if head:
        raise ParameterError(f"[scene] has unknown key(s) {sorted(head)}; allowed keys are ['description', 'duration', 'name']")
    return Scene(name=name, duration=float(duration), description=description,
                 tank=build_section(Tank, d["tank"], "tank"), liquid=build_section(Liquid, d["liquid"], "liquid"),
                 sph=SPHSettings.from_dict(d["sph"]), motion=dict(d.get("motion", {"kind": "rest"})),
                 body=_body(d["body"]) if "body" in d else None,
                 output=build_section(Output, d.get("output", {}), "output"))


def available_scenes() -> list[str]:
    """Names of the scenes shipped with the package."""
    return sorted(p.stem for p in SCENE_DIR.glob("*.toml"))


def load_scene(name_or_path: str | Path) -> Scene:
    """Load a shipped scene by name, or any scene file by path."""
    p = Path(name_or_path)
    if not p.suffix:
        p = SCENE_DIR / f"{name_or_path}.toml"
        if not p.exists():
            raise ParameterError(f"scene {str(name_or_path)!r} is unknown; shipped scenes are "
                                 f"{available_scenes()} (or give a path to a .toml file)")
    elif not p.exists():
        raise ParameterError(f"scene file {str(p)!r} does not exist")
    with open(p, "rb") as f:
        return scene_from_dict(tomllib.load(f))


def _body(table: dict) -> Body:
    if "mass" not in table:
        raise ParameterError("[body] lacks 'mass' (kg/m)")
    return build_section(Body, table, "body")
