"""Recipe files (YAML) into validated steps bound to a scene.

A recipe that names an unknown verb, object or phase never starts: every
problem is reported at once as `path:line: message` (exit 2).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from behaviours.phases import PHASES_BY_VERB
from executive.errors import InputError
from executive.inputs.scenes import resolve_scene
from executive.inputs.validation import Problems, describe, did_you_mean, line_of, own_line
from executive.inputs.yaml_lines import LineDict, LineList, YamlSyntaxError, load_yaml
from world.pieces import peel_of, pieces_of
from world.scene import ItemSpec, Scene

# verb -> (required fields, optional fields with defaults)
STEP_FIELDS: dict[str, tuple[tuple[str, ...], dict[str, Any]]] = {
    "fetch": (("object", "to"), {}),
    "pick": (("object",), {"hand": None}),
    "put": (("object", "to"), {}),
    "move": (("object", "to"), {"from": None}),
    "transfer": (("object", "to"), {"from": None}),
    "open": (("object",), {}),
    "close": (("object",), {}),
    "turn_on": (("object",), {}),
    "turn_off": (("object",), {}),
    "cut": (("object", "with"), {"strokes": 4}),
    "peel": (("object", "with"), {"strokes": 4}),
    "bake": (("object",), {"seconds": 10}),
    "wait": (("seconds",), {}),
}
TRIGGER_KEYS = ("after_step", "in_step", "at_tick", "at_seconds")


@dataclass(frozen=True)
class Step:
    index: int  # 1-based
    verb: str
    fields: dict[str, Any]
    line: int
    # What the step makes (world.pieces): a cut's pieces, a peel's peel. Decided at
    # load, so that they are classified before the run.
    makes: tuple[ItemSpec, ...] = ()
    # A fetch or move of an item an earlier step cut: the pieces it carries, one by one.
    pieces: tuple[str, ...] = ()

    @property
    def object(self) -> str | None:
        return self.fields.get("object")

    def named_items(self, scene: Scene) -> list[str]:
        """Items this step names (object, tool, a vessel destination): its cleanup scope."""
        names = [self.fields.get(k) for k in ("object", "with", "to", "from")]
        item_names = {i.name for i in scene.items}
        made = [m.name for m in self.makes]
        return [n for n in names if isinstance(n, str) and n in item_names] + made + [
            p for p in self.pieces if p not in made]

    def describe(self) -> str:
        f = self.fields
        if self.verb in ("fetch", "move", "transfer", "put"):
            pieces = f" ({len(self.pieces)} pieces)" if self.pieces else ""
            return f"{self.verb} {f['object']}{pieces} → {f['to']}"
        if self.verb in ("cut", "peel"):
            return f"{self.verb} {f['object']} with {f['with']}"
        if self.verb == "wait":
            return f"wait {f['seconds']} s"
        if self.verb == "bake":
            return f"bake {f['object']} {f['seconds']} s"
        return f"{self.verb} {f['object']}"


@dataclass(frozen=True)
class AbortTrigger:
    """A scripted abort: exactly one of the condition fields is set."""

    kind: str = "abort"  # "abort", "drop" or "pause"
    after_step: int | None = None
    in_step: int | None = None
    phase: str | None = None
    at_tick: int | None = None
    at_seconds: float | None = None
    for_s: float | None = None  # a pause: resume this many simulated seconds later

    def describe(self) -> str:
        if self.for_s is not None:
            return f"{replace(self, for_s=None).describe()} for {self.for_s:g} s"
        if self.after_step is not None:
            return f"{self.kind} after step {self.after_step}"
        if self.in_step is not None:
            return f"{self.kind} when step {self.in_step} enters {self.phase}"
        if self.at_tick is not None:
            return f"{self.kind} at tick {self.at_tick}"
        return f"{self.kind} at {self.at_seconds} s"


@dataclass(frozen=True)
class Recipe:
    name: str
    scene: Scene
    steps: tuple[Step, ...]
    abort: AbortTrigger | None = None
    source: str = "<inline>"
    extra: dict[str, Any] = field(default_factory=dict)
    # Further scripted requests after the first (`abort:` given as a list), e.g. a
    # second abort during the cleanup, or a drop.
    more_aborts: tuple[AbortTrigger, ...] = ()
    pauses: tuple[AbortTrigger, ...] = ()  # scripted pauses (`pause:`), each resumed after for_s

    @property
    def made_items(self) -> tuple[ItemSpec, ...]:
        """Every item the steps make (pieces, peels), in step order."""
        return tuple(m for s in self.steps for m in s.makes)

    @property
    def triggers(self) -> tuple[AbortTrigger, ...]:
        return ((self.abort,) if self.abort is not None else ()) + self.more_aborts + self.pauses


def load_recipe(path: Path, scene_override: Scene | None = None) -> Recipe:
    """Read and validate a recipe file; raise InputError listing every problem."""
    shown = str(path)
    try:
        data = load_yaml(path)
    except OSError as err:
        raise InputError([f"{shown}:1: cannot read recipe file: {err.strerror or err}"]) from err
    except YamlSyntaxError as err:
        raise InputError([f"{shown}:{err.line}: {err.message}"]) from err
    return parse_recipe(data, shown, path.resolve().parent, scene_override)


def parse_recipe(data: Any, path: str, base_dir: Path, scene_override: Scene | None = None
                 ) -> Recipe:
    problems = Problems(path)
    if not isinstance(data, dict):
        problems.add(own_line(data, 1), f"a recipe must be a mapping, found {describe(data)}")
        problems.raise_if_any()
    base = own_line(data, 1)
    for key in sorted(set(data) - {"name", "scene", "steps", "abort", "pause", "description"},
                      key=str):
        problems.add(line_of(data, key, base), f"unknown recipe field {key!r} "
                     "(expected name, scene, steps, abort, pause, description)")
    name = data.get("name", Path(path).stem)
    if not isinstance(name, str) or not name:
        problems.add(line_of(data, "name", base),
                     f"recipe name must be text, found {describe(name)}")
        name = Path(path).stem

    scene: Scene | None = scene_override
    if scene is None:
        try:
            scene = resolve_scene(data.get("scene", "default"), base_dir, path,
                                  line_of(data, "scene", base))
        except InputError as err:
            problems.messages.extend(err.problems)

    steps = _parse_steps(data, problems, base, scene)
    # The abort's step range is the recipe's, not that of the steps that validated:
    # a misspelt name in step 1 must not also make `in_step: 2` out of range.
    raw_steps = data.get("steps")
    n_steps = len(raw_steps) if isinstance(raw_steps, list) else len(steps)
    triggers: list[AbortTrigger] = []
    pauses: list[AbortTrigger] = []
    for what in ("abort", "pause"):
        if what not in data:
            continue
        raw = data[what]
        line = line_of(data, what, base)
        entries = raw if isinstance(raw, list) else [raw]
        if isinstance(raw, list) and not raw:
            problems.add(line, f"{what}: an empty list; give a trigger or leave {what} out")
        for i, entry in enumerate(entries):
            where = raw.line_of(i) if isinstance(raw, LineList) else line
            trigger = _parse_trigger(entry, problems, where, steps, default_kind="abort",
                                     what=what, n_steps=n_steps)
            if trigger is not None:
                (triggers if what == "abort" else pauses).append(trigger)
    problems.raise_if_any()
    assert scene is not None
    return Recipe(name=name, scene=scene, steps=tuple(steps),
                  abort=triggers[0] if triggers else None, source=path,
                  more_aborts=tuple(triggers[1:]), pauses=tuple(pauses))


def _parse_steps(data: dict, problems: Problems, base: int, scene: Scene | None) -> list[Step]:
    raw = data.get("steps")
    if raw is None:
        problems.add(base, "recipe has no 'steps' list")
        return []
    if not isinstance(raw, list) or not raw:
        problems.add(line_of(data, "steps", base), f"'steps' must be a non-empty list, "
                     f"found {describe(raw)}")
        return []
    steps = []
    made = _Made(scene)
    for i, entry in enumerate(raw):
        line = line_of(raw, i, own_line(raw, base))
        step = _parse_step(entry, i + 1, line, problems, made.scene)
        if step is not None and scene is not None:
            step = made.after(step, problems)
        if step is not None:
            steps.append(step)
    return steps


class _Made:
    """What the steps so far have cut and peeled, for the steps after them: a later
    step may name a piece or a peel as any scene item; a fetch or move of an item cut
    into pieces carries every piece; any other use of a cut item is an error (it is
    no longer there), and so is peeling an item twice."""

    def __init__(self, scene: Scene | None) -> None:
        self.scene = scene
        self.cut: dict[str, tuple[int, tuple[str, ...]]] = {}  # item -> (step, pieces)
        self.peeled: dict[str, int] = {}

    def after(self, step: Step, problems: Problems) -> Step | None:
        assert self.scene is not None
        f, tag = step.fields, f"step {step.index} ({step.verb})"
        for key in ("object", "with", "to", "from"):
            name = f.get(key)
            if name not in self.cut:
                continue
            by, pieces = self.cut[name]
            if key == "object" and step.verb in ("fetch", "move", "transfer"):
                step = replace(step, pieces=pieces)
                continue
            problems.add(step.line, f"{tag}: {name!r} is cut into {len(pieces)} pieces by "
                         f"step {by} ({', '.join(pieces)}); name a piece")
            return None
        obj = f.get("object")
        spec = self.scene.item(obj) if isinstance(obj, str) else None
        if spec is None or step.verb not in ("cut", "peel"):
            return step
        taken = self.scene.names
        if step.verb == "peel":
            if obj in self.peeled:
                problems.add(step.line, f"{tag}: {obj!r} is already peeled by step "
                             f"{self.peeled[obj]}")
                return None
            self.peeled[obj] = step.index
            makes: tuple[ItemSpec, ...] = (peel_of(spec, taken),)
        else:
            makes = pieces_of(spec, int(f.get("strokes", 4)), taken)
            self.cut[obj] = (step.index, tuple(m.name for m in makes))
        self.scene = replace(self.scene, items=(*self.scene.items, *makes))
        return replace(step, makes=makes)


def _parse_step(entry: Any, index: int, line: int, problems: Problems, scene: Scene | None
                ) -> Step | None:
    verbs = ", ".join(STEP_FIELDS)
    if not isinstance(entry, dict) or len(entry) != 1:
        problems.add(line, f"step {index} must be one verb with its fields, e.g. "
                     f"'- fetch: {{object: bowl, to: kitchen_counter}}', found {describe(entry)}")
        return None
    verb, fields = next(iter(entry.items()))
    line = own_line(fields, line)
    if verb not in STEP_FIELDS:
        problems.add(line, f"step {index}: unknown verb {verb!r} (expected one of {verbs})")
        return None
    if not isinstance(fields, dict):
        problems.add(line, f"step {index} ({verb}): fields must be a mapping, "
                     f"found {describe(fields)}")
        return None
    required, optional = STEP_FIELDS[verb]
    values: dict[str, Any] = dict(optional)
    ok = True
    for key in fields:
        if key not in required and key not in optional:
            expected = ", ".join([*required, *optional])
            problems.add(line_of(fields, key, line), f"step {index} ({verb}): unknown field "
                         f"{key!r} (expected {expected})")
            ok = False
    for key in required:
        if key not in fields:
            problems.add(line, f"step {index} ({verb}): missing field {key!r}")
            ok = False
    for key, value in fields.items():
        values[key] = value
    if not ok:
        return None
    step = Step(index, verb, values, line)
    if scene is not None and not _check_step_against_scene(step, fields, scene, problems):
        return None
    return step


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _check_step_against_scene(step: Step, fields: LineDict | dict, scene: Scene,
                              problems: Problems) -> bool:
    items = {i.name for i in scene.items}
    fixtures = {f.name: f for f in scene.fixtures}
    tag = f"step {step.index} ({step.verb})"
    ok = True

    def bad(key: str, message: str) -> None:
        nonlocal ok
        problems.add(line_of(fields, key, step.line), f"{tag}: {message}")
        ok = False

    for key, value in step.fields.items():
        if key in ("object", "to", "with", "from", "hand") and value is not None and (
                not isinstance(value, str)):
            bad(key, f"{key!r} must be a name, found {describe(value)}")
    if not ok:
        return False
    obj = step.fields.get("object")
    if step.verb in ("open", "close"):
        if obj not in fixtures or not fixtures[obj].opens:
            openable = ", ".join(n for n, f in fixtures.items() if f.opens) or "none"
            openable += did_you_mean(str(obj), [n for n, f in fixtures.items() if f.opens])
            bad("object", f"{obj!r} is not an openable fixture of scene {scene.name!r} "
                f"(openable: {openable})")
    elif step.verb in ("turn_on", "turn_off"):
        if obj not in fixtures or not fixtures[obj].switchable:
            switchable = ", ".join(n for n, f in fixtures.items() if f.switchable) or "none"
            bad("object", f"{obj!r} is not a switchable fixture of scene {scene.name!r} "
                f"(switchable: {switchable})")
    elif step.verb != "wait" and obj not in items:
        where = ("a fixture, not a movable item" if obj in fixtures
                 else "not in the scene" + did_you_mean(str(obj), items))
        bad("object", f"object {obj!r} is {where} (scene {scene.name!r})")
    for key in ("to", "from"):
        target = step.fields.get(key)
        if target is not None and target not in fixtures and target not in items:
            bad(key, f"{key!r} names {target!r}, which is not a fixture or item of scene "
                f"{scene.name!r}" + did_you_mean(target, [*fixtures, *items]))
        elif target is not None and target == obj:
            bad(key, f"{key!r} cannot be the object itself")
    tool = step.fields.get("with")
    if tool is not None and tool not in items:
        bad("with", f"tool {tool!r} is not an item of scene {scene.name!r}"
            + did_you_mean(tool, items))
    hand = step.fields.get("hand")
    if hand is not None and hand not in ("left", "right"):
        bad("hand", f"hand must be left or right, found {describe(hand)}")
    for key in ("seconds", "strokes"):
        if key in step.fields and (not _number(step.fields[key]) or step.fields[key] < 0 or (
                key == "strokes" and (not isinstance(step.fields[key], int)
                                      or step.fields[key] < 1))):
            bad(key, f"{key!r} must be a positive number, found {describe(step.fields[key])}")
        elif key in step.fields and key == "seconds" and step.fields[key] > 3600:
            bad(key, f"{key!r} is {step.fields[key]}: at most 3600")
    if step.verb == "bake":
        ovens = [f.name for f in scene.fixtures if f.opens and f.switchable]
        if ovens:
            step.fields["oven"] = ovens[0]
        else:
            bad("object", f"scene {scene.name!r} has no oven (a fixture that opens and is "
                "switchable)")
    return ok


def parse_trigger(value: Any, path: str, line: int, steps: list[Step] | tuple[Step, ...],
                  default_kind: str = "abort") -> AbortTrigger:
    """Validate a trigger given outside a recipe file (the CLI's --abort-* flags)."""
    problems = Problems(path)
    trigger = _parse_trigger(value, problems, line, list(steps), default_kind)
    problems.raise_if_any()
    assert trigger is not None
    return trigger


def _parse_trigger(value: Any, problems: Problems, line: int, steps: list[Step],
                   default_kind: str, what: str = "abort", n_steps: int | None = None
                   ) -> AbortTrigger | None:
    """One trigger of `abort:` (kind abort or drop) or of `pause:` (kind pause, and
    `for_s`, how long until the script resumes). `n_steps`: how many steps the
    recipe has (default: those that validated)."""
    line = own_line(value, line)
    if not isinstance(value, dict):
        problems.add(line, f"{what} must be a mapping such as {{after_step: 1}}, "
                     f"found {describe(value)}")
        return None
    allowed = {*TRIGGER_KEYS, "phase", "kind"} if what == "abort" else {*TRIGGER_KEYS, "phase",
                                                                        "for_s"}
    for key in sorted(set(value) - allowed, key=str):
        problems.add(line_of(value, key, line), f"{what}: unknown field {key!r} "
                     f"(expected one of {', '.join(TRIGGER_KEYS)}, "
                     + ("phase, kind)" if what == "abort" else "phase, for_s)"))
    given = [k for k in TRIGGER_KEYS if k in value]
    if len(given) != 1:
        problems.add(line, f"{what}: give exactly one of {', '.join(TRIGGER_KEYS)}, "
                     f"found {', '.join(given) or 'none'}")
        return None
    kind = "pause" if what == "pause" else value.get("kind", default_kind)
    for_s = value.get("for_s")
    if for_s is not None and (not _number(for_s) or for_s < 0):
        problems.add(line_of(value, "for_s", line),
                     f"pause: for_s must be a number of seconds >= 0, found {describe(for_s)}")
        return None
    trigger = _parse_condition(value, problems, line, steps, kind, what,
                               len(steps) if n_steps is None else n_steps)
    if trigger is None or for_s is None:
        return trigger
    return replace(trigger, for_s=float(for_s))


def _parse_condition(value: dict, problems: Problems, line: int, steps: list[Step],
                     kind: Any, what: str, n_steps: int) -> AbortTrigger | None:
    given = [k for k in TRIGGER_KEYS if k in value]
    key = given[0]
    if kind not in (("pause",) if what == "pause" else ("abort", "drop")):
        problems.add(line_of(value, "kind", line), f"{what}: kind must be abort or drop, "
                     f"found {describe(kind)}")
        return None
    raw = value[key]
    where = line_of(value, key, line)
    if key in ("after_step", "in_step") and (
            isinstance(raw, bool) or not isinstance(raw, int) or not 1 <= raw <= max(n_steps, 1)):
        problems.add(where, f"{what}: {key} must be a step number from 1 to {n_steps}, "
                     f"found {describe(raw)}")
        return None
    if key == "in_step":
        phase = value.get("phase")
        step = next((s for s in steps if s.index == raw), None)
        phases = PHASES_BY_VERB[step.verb] if step else ()
        if not isinstance(phase, str):
            problems.add(line, f"{what}: in_step needs a phase (step {raw} has "
                         f"{', '.join(dict.fromkeys(phases)) or 'no known phases'})")
            return None
        if step is not None and phase not in phases:
            problems.add(line_of(value, "phase", line), f"{what}: step {raw} ({step.verb}) has no "
                         f"phase {phase!r} (its phases: {', '.join(dict.fromkeys(phases))})")
            return None
        return AbortTrigger(kind=kind, in_step=raw, phase=phase)
    if "phase" in value:
        problems.add(line_of(value, "phase", line), f"{what}: phase goes with in_step only")
        return None
    if key == "at_tick":
        if isinstance(raw, bool) or not isinstance(raw, int) or raw < 0:
            problems.add(where, f"{what}: at_tick must be a whole number >= 0, "
                         f"found {describe(raw)}")
            return None
        return AbortTrigger(kind=kind, at_tick=raw)
    if key == "at_seconds":
        if not _number(raw) or raw < 0:
            problems.add(where, f"{what}: at_seconds must be a number >= 0, found {describe(raw)}")
            return None
        return AbortTrigger(kind=kind, at_seconds=float(raw))
    return AbortTrigger(kind=kind, after_step=raw)
