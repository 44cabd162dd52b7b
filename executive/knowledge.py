"""Classification of a whole scene, done once when the scene loads so that an
abort never waits on knowledge."""

from __future__ import annotations

import time
from dataclasses import dataclass

from ontology_client import Classifier
from sim.scene import Scene


@dataclass(frozen=True)
class SceneKnowledge:
    types: dict[str, str]  # PDDL type of every item and fixture, by scene name
    records: dict[str, dict[str, str]]  # report's `classification`: type, source, evidence
    elapsed_ms: float


def classify_scene(scene: Scene, classifier: Classifier) -> SceneKnowledge:
    t0 = time.perf_counter()
    types: dict[str, str] = {}
    records: dict[str, dict[str, str]] = {}
    for fixture in scene.fixtures:
        c = classifier.classify_fixture(fixture.kind, fixture.opens, fixture.switchable)
        types[fixture.name] = c.type
        records[fixture.name] = {"kind": fixture.kind, "type": c.type, "source": c.source,
                                 "evidence": c.evidence}
    for item in scene.items:
        c = classifier.classify(item.kind, item.properties)
        types[item.name] = c.type
        records[item.name] = {"kind": item.kind, "type": c.type, "source": c.source,
                              "evidence": c.evidence}
    return SceneKnowledge(types, records, (time.perf_counter() - t0) * 1000)
