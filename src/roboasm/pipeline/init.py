"""``roboasm init DESIGN.step``: any STEP assembly (or Fusion 360 Gallery JSON) becomes a design folder.

Written: the CAD file, ``design.toml``, ``descriptions.yaml`` (one guessed entry per part, marked
``guess: true``), the extracted ``assembly.json`` with meshes and the derived sequence, a
``workcell.toml`` (the default cell, or the user's, with a kit-tray slot, grippers and grasp frames
for every part) and ``reachability.txt``: which robot reaches every slot, the vise and each
insertion approach, with suggestions for what does not.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import tomli_w
import yaml

from roboasm.errors import CadError, InputError, RoboasmError

if TYPE_CHECKING:
    from roboasm.design.model import Assembly
    from roboasm.design.raw import RawPart
    from roboasm.design.shape_guess import ShapeGuess
    from roboasm.planning.autocell import AutoCell
    from roboasm.workcell.config import WorkcellConfig

__all__ = ["InitReport", "init_design"]

_KEPT = {"fusion360-gallery": "fusion", "mesh": "parts"}
"""Where a design made of several files is kept in a design folder: a Fusion 360 Gallery export
(body files beside its JSON), a mesh assembly (meshes beside the poses file)."""


@dataclass(frozen=True)
class InitReport:
    """What ``roboasm init`` wrote and found."""

    folder: Path
    parts: int
    guessed: int
    derived_sequence: bool
    warnings: list[str] = field(default_factory=list)
    unholdable: dict[str, str] = field(default_factory=dict)
    reach: list[str] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)
    name: str = ""

    def lines(self) -> list[str]:
        """The summary printed on stderr."""
        out = [
            f"design folder: {self.folder}",
            f"parts: {self.parts} ({self.guessed} descriptions guessed from CAD names or shapes: "
            "confirm them in descriptions.yaml)",
            "sequence: derived by disassembly" if self.derived_sequence else "sequence: from the CAD file",
        ]
        out += [f"warning: {w}" for w in self.warnings]
        out += [f"no gripper can hold {p}: {why}" for p, why in self.unholdable.items()]
        out += ["reachability:", *(f"  {line}" for line in self.reach)]
        if self.ready:
            task = f'"Assemble the {(self.name or self.folder.name).replace("_", " ")}"'
            return [*out, f"next: roboasm run {self.folder} --task {task}"]
        out += [f"problem: {p}" for p in self.problems if p.endswith("(see the warning)")]
        count = len(self.problems) + len(self.unholdable)
        problems = f"{count} problem{'s' * (count > 1)}"
        return [*out, f"not ready: {problems} above; {self.folder} is kept as written"]

    @property
    def ready(self) -> bool:
        """Every part can be held and nothing stands in the way of ``roboasm run``."""
        return not self.problems and not self.unholdable


def init_design(
    source: Path, out: Path | None = None, workcell: Path | None = None, base: str | None = None
) -> InitReport:
    """Make a design folder for the assembly in ``source``; ``base`` (a part id, CAD name or
    instance path) is the engineer's base part, else init chooses it."""
    from roboasm.design.extract import read_cad

    raw = read_cad(source)
    if len(raw.parts) < 2:
        raise CadError(
            f"holds {len(raw.parts)} solid and no assembly",
            str(source),
            "give an assembly of two or more parts",
        )
    folder = out or Path(_design_name(source))
    cad = _prepare(folder, source, raw.format)
    guessed = _write_sidecars(folder, source, cad, raw.parts)
    return _extract_and_equip(folder, workcell, guessed, base)


def _design_name(source: Path) -> str:
    """The CAD file's stem; for a Gallery export's ``assembly.json`` (every export's name), its
    folder's."""
    if source.is_dir():
        return _slug(source.resolve().name)
    named = source.name in ("assembly.json", "poses.yaml", "config.json")
    return _slug(source.parent.resolve().name if named else source.stem)


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() else "_" for c in text.lower()).strip("_") or "design"


def _prepare(folder: Path, source: Path, kind: str) -> str:
    """Copy the CAD file into ``folder``; its name there, as ``design.toml`` gives it. A Fusion
    export goes to ``fusion/`` with its body files (its ``assembly.json`` is not the extracted
    one)."""
    if (folder / "design.toml").exists():
        raise InputError(
            f"{folder} already holds a design", str(folder), "choose another --out, or remove it"
        )
    folder.mkdir(parents=True, exist_ok=True)
    if kind not in _KEPT:
        if source.resolve() != (folder / source.name).resolve():
            shutil.copyfile(source, folder / source.name)
        return source.name
    files = _kept_files(source, kind)
    (folder / _KEPT[kind]).mkdir(exist_ok=True)
    for file in files:
        if file.resolve() != (folder / _KEPT[kind] / file.name).resolve():
            shutil.copyfile(file, folder / _KEPT[kind] / file.name)
    return f"{_KEPT[kind]}/{files[0].name}"


def _kept_files(source: Path, kind: str) -> list[Path]:
    """The file that names the parts first, then the files it refers to."""
    if kind == "mesh":
        from roboasm.design.mesh_reader import mesh_files, poses_file

        return mesh_files(poses_file(source))
    from roboasm.design.fusion_bodies import body_files

    return [source, *body_files(source)]


def _write_sidecars(folder: Path, source: Path, cad: str, parts: list[RawPart]) -> int:
    name = _design_name(source)
    design = {
        "name": name,
        "cad": cad,
        "task": f"Assemble the {name.replace('_', ' ')}",
        "collision": "fast",
    }
    (folder / "design.toml").write_text(tomli_w.dumps(design), encoding="utf-8")
    shapes: dict[str, ShapeGuess | None] = {}  # instances of one product share its shape's guess
    entries = {part.name: _guess(part, shapes) for part in parts}
    header = (
        "# Guessed by roboasm init from the CAD names or, where a name says nothing, from the shape:\n"
        "# confirm each entry, then set guess: false.\n"
    )
    text = yaml.safe_dump(entries, sort_keys=False, allow_unicode=True)
    (folder / "descriptions.yaml").write_text(header + text, encoding="utf-8")
    return len(entries)


def _guess(part: RawPart, shapes: dict[str, ShapeGuess | None]) -> dict[str, object]:
    """The name's guess; where the name names no known kind of part, the shape's (read once per product)."""
    from roboasm.design.guess import guess_entry, material_for
    from roboasm.design.shape_guess import guess_from_shape

    e = guess_entry(part.name)
    text, klass, material = e.description, e.part_class, e.material
    if klass == "part" and part.shape is not None:
        if part.product not in shapes:
            shapes[part.product] = guess_from_shape(part.shape)
        shaped = shapes[part.product]
        if shaped is not None:
            text, klass = shaped.description, shaped.part_class
            material = material_for(part.name, klass)
    return {"description": text, "class": klass, "material": material, "guess": True}


def _extract_and_equip(folder: Path, workcell: Path | None, guessed: int, given: str | None) -> InitReport:
    from roboasm.design.jobs import extract_to_files
    from roboasm.planning.autocell import load_default_cell
    from roboasm.planning.grasps import shapes
    from roboasm.planning.setup import choose_setup
    from roboasm.workcell.config import load_workcell_config

    first = extract_to_files(folder, None, True).assembly
    base, dropped = (
        _for_this_design(load_workcell_config(workcell), first) if workcell else (load_default_cell(), [])
    )
    source = f"{workcell or 'the default cell'}"
    equipped: dict[tuple[str, str], _Equipped] = {}

    def attempt(part: str, up: str) -> tuple[int, tuple[str, ...]]:
        _set_setup(folder, first.part(part).path, up)
        same = (part, up) == (first.base_part, "+z") and not equipped  # as the files stand
        done = equipped[(part, up)] = _equip(folder, base, source, first if same else None)
        return done.stage, tuple(done.problems)

    setup = choose_setup(first, shapes(first, folder), attempt, _base_part(first, given, folder))
    key = (setup.chosen.base, setup.chosen.up)
    if key != (setup.tried[-1].base, setup.tried[-1].up):  # the files hold the last one tried
        attempt(*key)
    done = equipped[key]
    if done.held_order:
        _write_sequence(folder, done.assembly)
    assembly = done.assembly
    cell = done.cell or _write_cell(folder, assembly, base, source)
    reach, problems = done.reach or _reachability(folder)
    _prepend(folder / "reachability.txt", setup.lines())
    problems += [
        f"{pid} goes in from below: not doable in this cell (see the warning)" for pid in cell.upward
    ]
    return InitReport(
        folder,
        len(assembly.parts),
        guessed,
        assembly.sequence_derived,
        [*assembly.warnings, *dropped, *cell.warnings],
        dict(cell.unholdable),
        [*setup.lines(), *reach],
        problems,
        assembly.name,
    )


def _base_part(assembly: Assembly, given: str | None, folder: Path) -> str | None:
    """The engineer's base part (an id): ``--base``, else the first step of a given sequence.yaml;
    one clear error where they disagree; None to let init choose."""
    from roboasm.design.sequence import PartIndex

    index = PartIndex(
        [p.id for p in assembly.parts], [p.name for p in assembly.parts], [p.path for p in assembly.parts]
    )
    chosen = None if given is None else assembly.parts[index.resolve(given, "--base")].id
    first = assembly.sequence[0].part if assembly.sequence and not assembly.sequence_derived else None
    if chosen is not None and first is not None and chosen != first:
        raise InputError(
            f"--base {given} is {chosen}, but sequence.yaml starts with {first} (its base part)",
            str(folder / "sequence.yaml"),
            f"start the sequence with {chosen}, or give --base {first}",
        )
    return chosen or first


@dataclass(frozen=True)
class _Equipped:
    """One candidate set-up as written to the folder: its assembly, cell (None where parts go in from
    below: no cell was generated) and reachability (lines and problems; None where other problems
    made the reachability report pointless)."""

    assembly: Assembly
    cell: AutoCell | None
    reach: tuple[list[str], list[str]] | None
    held_order: bool = False
    """The sequence was derived preferring orders in which every part can be held (a cell-aware
    choice that ``roboasm extract`` alone would not make again: it is written to sequence.yaml)."""

    @property
    def problems(self) -> list[str]:
        """What stands in the way of this set-up."""
        upward = [f"{pid} goes in from below" for pid in _upward(self.assembly)]
        stuck = [] if self.assembly.sequence else ["no sequence: no part-by-part disassembly found"]
        held = [f"no gripper holds {pid} at its mate" for pid in (self.cell.unholdable if self.cell else ())]
        return [*stuck, *upward, *held, *(self.reach[1] if self.reach else [])]

    @property
    def stage(self) -> int:
        """How far its judgement got (:mod:`roboasm.planning.setup`'s stages)."""
        from roboasm.planning.setup import FEASIBLE, NO_SEQUENCE, UNHELD, UNREACHED

        if self.cell is None or _upward(self.assembly) or not self.assembly.sequence:
            return NO_SEQUENCE
        if self.cell.unholdable or self.reach is None:
            return UNHELD
        return UNREACHED if self.reach[1] else FEASIBLE


def _upward(assembly: Assembly) -> list[str]:
    """The parts that go in from below their host (what :func:`auto_workcell` calls ``upward``)."""
    from roboasm.planning.holding import from_below

    return [s.part for s in assembly.sequence if s.host is not None and from_below(s.direction or (0, 0, -1))]


def _equip(folder: Path, base: WorkcellConfig, source: str, extracted: Assembly | None) -> _Equipped:
    """Extract the design as ``design.toml`` sets it up (unless ``extracted`` is that already) and,
    unless parts go in from below, generate its cell (deriving the sequence again, preferring orders
    in which every part can be held, where some part cannot) and, if that leaves no problem, check
    what the robots reach."""
    from roboasm.design.jobs import extract_to_files
    from roboasm.planning.holding import holdable_in

    assembly = extracted or extract_to_files(folder, None, True).assembly
    if _upward(assembly) or not assembly.sequence:
        return _Equipped(assembly, None, None)
    cell = _write_cell(folder, assembly, base, source)
    held = False
    if (cell.unholdable or cell.pushed) and assembly.sequence_derived:
        holdable = holdable_in(assembly, folder, base)
        again = extract_to_files(folder, None, True, holdable=holdable).assembly
        better = _write_cell(folder, again, base, source)
        held = _held_worse(better, again) < _held_worse(cell, assembly)
        if held:
            assembly, cell = again, better
        else:  # no better: the files go back to the plain order
            (folder / "assembly.json").write_text(assembly.to_json(), encoding="utf-8")
            _save_cell(folder, assembly, cell, source)
    if _upward(assembly) or cell.unholdable:
        return _Equipped(assembly, cell, None, held)
    return _Equipped(assembly, cell, _reachability(folder), held)


def _held_worse(cell: AutoCell, assembly: Assembly) -> tuple[int, int]:
    """How far an order is from every part held to its seat, worst first: the parts it cannot do
    (no gripper holds them, or they go in from below), then those it pushes home."""
    return len(cell.unholdable) + len(_upward(assembly)), len(cell.pushed)


def _write_sequence(folder: Path, assembly: Assembly) -> None:
    """Write the assembly's sequence to ``sequence.yaml`` (parts by instance path)."""
    paths = {p.id: p.path for p in assembly.parts}
    steps: list[dict[str, object]] = []
    for s in sorted(assembly.sequence, key=lambda s: s.index):
        step: dict[str, object] = {"part": paths[s.part]}
        if s.host is not None:
            step[s.relation if s.relation != "base" else "onto"] = paths[s.host]
        if s.direction is not None:
            step["direction"] = [round(float(v), 6) for v in s.direction]
        steps.append(step)
    header = (
        "# Derived by roboasm init: the disassembly order in which every part can be held as it goes in\n"
        "# (the cell's grippers decided it, so a plain re-extract keeps it from here). Edit freely.\n"
    )
    text = yaml.safe_dump({"steps": steps}, sort_keys=False, allow_unicode=True)
    (folder / "sequence.yaml").write_text(header + text, encoding="utf-8")


def _write_cell(folder: Path, assembly: Assembly, base: WorkcellConfig, source: str) -> AutoCell:
    """Generate the cell for ``assembly`` and write ``workcell.toml``."""
    from roboasm.planning.autocell import auto_workcell

    cell = auto_workcell(assembly, base, folder=folder)
    _save_cell(folder, assembly, cell, source)
    return cell


def _save_cell(folder: Path, assembly: Assembly, cell: AutoCell, source: str) -> None:
    """Write ``workcell.toml`` for the generated ``cell``."""
    from roboasm.planning.autocell import workcell_toml

    header = f"Workcell for {assembly.name}, generated by roboasm init from {source}."
    (folder / "workcell.toml").write_text(workcell_toml(cell.config, header), encoding="utf-8")


def _for_this_design(config: WorkcellConfig, assembly: Assembly) -> tuple[WorkcellConfig, list[str]]:
    """The user's cell without the tray slots and grasps that name parts of another design."""
    from roboasm.workcell.layout import matching_parts

    def known(ref: str) -> bool:
        try:
            matching_parts(assembly, ref, "workcell.toml")
        except RoboasmError:
            return False
        return True

    tray = config.tray
    slots = {k: v for k, v in (tray.slots if tray else {}).items() if known(k)}
    grasps = [g for g in config.grasps if known(g.part)]
    gone = (len(tray.slots) if tray else 0) - len(slots) + len(config.grasps) - len(grasps)
    update: dict[str, object] = {"grasps": grasps}
    if tray is not None:
        cradles = {k: v for k, v in tray.cradles.items() if known(k)}
        update["tray"] = tray.model_copy(update={"slots": slots, "cradles": cradles})
    note = [f"{gone} tray slots and grasps of the given workcell name other parts: left out"] if gone else []
    return config.model_copy(update=update), note


def _set_setup(folder: Path, ref: str, up: str) -> None:
    """Write the base part and its up axis into ``design.toml``."""
    import tomllib

    path = folder / "design.toml"
    design = tomllib.loads(path.read_text(encoding="utf-8")) | {"base_part": ref, "up": up}
    path.write_text(tomli_w.dumps(design), encoding="utf-8")


def _prepend(path: Path, lines: list[str]) -> None:
    path.write_text("\n".join(lines) + "\n" + path.read_text(encoding="utf-8"), encoding="utf-8")


def _reachability(folder: Path) -> tuple[list[str], list[str]]:
    """Write ``reachability.txt`` and ``.json``; its lines and problems."""
    from roboasm.planning.reach import reachability
    from roboasm.workcell.layout import load_layout

    report = reachability(load_layout(folder))
    (folder / "reachability.txt").write_text("\n".join(report.lines()) + "\n", encoding="utf-8")
    (folder / "reachability.json").write_text(
        json.dumps(json.loads(report.to_json()), indent=1), encoding="utf-8"
    )
    return report.lines(), report.problems()
