"""A design folder copied with every name replaced by a random word: the built-in planner's test bed.

Part names, products, paths, descriptions, the design's name, gripper names, titles and
descriptions, robot and camera names all change; ids, classes and geometry stay. A planner that
solves the copy does not depend on any name of the original.
"""

from __future__ import annotations

import json
import random
import re
import shutil
import tomllib
from pathlib import Path
from typing import Any

import tomli_w

__all__ = ["renamed_copy"]


def _word(rng: random.Random, used: set[str]) -> str:
    while True:
        word = "".join(rng.choice("bcdfghjklmnpqrstvwxz") + rng.choice("aeiou") for _ in range(3))
        if word not in used:
            used.add(word)
            return word


def renamed_copy(source: Path, target: Path, seed: int = 7) -> dict[str, str]:
    """Copy ``source`` to ``target`` with random names; returns old name -> new name."""
    rng, used = random.Random(seed), set[str]()
    shutil.copytree(source, target, ignore=shutil.ignore_patterns("*.step", "*.py", "runs"))
    assembly = json.loads((target / "assembly.json").read_text())
    names = {p["name"] for p in assembly["parts"]} | {p["product"] for p in assembly["parts"]}
    mapping = {n: _word(rng, used).capitalize() for n in sorted(names)}
    for part in assembly["parts"]:
        part["name"], part["product"] = mapping[part["name"]], mapping[part["product"]]
        part["path"] = f"/{_word(rng, used)}/{part['name']}"
        part["description"] = f"{_word(rng, used)} {_word(rng, used)}"
    mapping[assembly["name"]] = assembly["name"] = _word(rng, used)
    (target / "assembly.json").write_text(json.dumps(assembly, indent=1))
    config = tomllib.loads((target / "workcell.toml").read_text())
    mapping |= _rename_cell(config, mapping, rng, used)
    (target / "workcell.toml").write_text(tomli_w.dumps(config))
    return mapping


def _rename_cell(
    config: dict[str, Any], parts: dict[str, str], rng: random.Random, used: set[str]
) -> dict[str, str]:
    tools = {g["name"]: f"{_word(rng, used)}_{_word(rng, used)}" for g in config["grippers"]}
    robots = {r["name"]: f"{_word(rng, used)}_{_word(rng, used)}" for r in config["robots"]}
    for g in config["grippers"]:
        g["name"], g["title"] = tools[g["name"]], _word(rng, used).capitalize()
        g["description"] = f"{_word(rng, used)} {_word(rng, used)} {_word(rng, used)}."
    for r in config["robots"]:
        r["name"] = robots[r["name"]]
        if "camera" in r:
            r["camera"]["name"] = f"{r['name']}_{_word(rng, used)}"
    config["mounted"] = {robots[r]: tools[t] for r, t in config.get("mounted", {}).items()}
    config["rack"]["slots"] = {tools[t]: v for t, v in config["rack"]["slots"].items()}
    config["tray"]["slots"] = {_instance(k, parts): v for k, v in config["tray"]["slots"].items()}
    for grasp in config.get("grasps", []):
        grasp["part"], grasp["gripper"] = _instance(grasp["part"], parts), tools[grasp["gripper"]]
    return tools | robots


def _instance(ref: str, parts: dict[str, str]) -> str:
    """``Name[2]`` -> ``New[2]``."""
    match = re.fullmatch(r"(.*?)(\[\d+\])?", ref)
    assert match is not None
    return parts[match.group(1)] + (match.group(2) or "")
