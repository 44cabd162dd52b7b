"""Classification of a whole scene, done once when the scene loads so that an
abort never waits on knowledge. With an endpoint, the scene's kinds go out
in one batch per question; failures fall back to the shipped WordNet and are
noted for the report. What the recipe will make (a cut's pieces, a peel's peel:
world.pieces) is classified with the scene, so the cleanup knows their types."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

from ontology_client import Classifier
from world.scene import ItemSpec, Scene


@dataclass(frozen=True)
class SceneKnowledge:
    types: dict[str, str]  # PDDL type of every item and fixture, by scene name
    records: dict[str, dict[str, str]]  # report's `classification`: type, source, evidence
    elapsed_ms: float
    notes: list[str] = field(default_factory=list)  # endpoint failures and fallbacks


def classify_scene(scene: Scene, classifier: Classifier, made: Sequence[ItemSpec] = ()
                   ) -> SceneKnowledge:
    t0 = time.perf_counter()
    types: dict[str, str] = {}
    records: dict[str, dict[str, str]] = {}
    for fixture in scene.fixtures:
        c = classifier.classify_fixture(fixture.kind, fixture.opens, fixture.switchable)
        types[fixture.name] = c.type
        records[fixture.name] = {"kind": fixture.kind, "type": c.type, "source": c.source,
                                 "evidence": c.evidence}
    items = (*scene.items, *made)
    classifier.load([item.kind for item in items])
    decided = classifier.classify_items({i.name: (i.kind, i.properties) for i in items})
    for item in items:
        c = decided[item.name]
        types[item.name] = c.type
        records[item.name] = {"kind": item.kind, "type": c.type, "source": c.source,
                              "evidence": c.evidence}
    return SceneKnowledge(types, records, (time.perf_counter() - t0) * 1000,
                          list(classifier.notes))
