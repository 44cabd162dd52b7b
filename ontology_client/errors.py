"""Exceptions the ontology client raises, so callers can map them to exit codes."""

from __future__ import annotations


class OntologyError(Exception):
    """Base of every error this package raises on purpose."""


class OntologyUnavailable(OntologyError):
    """The requested knowledge source cannot be used (not implemented, unreachable, broken).

    The classifier falls back to the shipped WordNet when a remote source
    raises this (or anything else), and says so in evidence and notes; it
    never falls back silently.
    """


class KnowledgeGraphError(OntologyError):
    """The shipped WordNet index could not be read (missing or malformed)."""


class EndpointError(OntologyUnavailable):
    """A SPARQL endpoint call failed: unreachable, too slow, an HTTP error or a bad answer.

    `problem` reads after the endpoint's URL in notes and evidence, e.g.
    "unreachable (connection refused in 1 ms)"; `kind` is one of
    `unreachable`, `timeout`, `http`, `bad-response`, `error`.
    """

    def __init__(self, endpoint: str, problem: str, kind: str, elapsed_s: float) -> None:
        super().__init__(f"endpoint {endpoint} {problem}")
        self.endpoint = endpoint
        self.problem = problem
        self.kind = kind
        self.elapsed_s = elapsed_s
