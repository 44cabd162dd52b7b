"""Exceptions the ontology client raises, so callers can map them to exit codes."""

from __future__ import annotations


class OntologyError(Exception):
    """Base of every error this package raises on purpose."""


class OntologyUnavailable(OntologyError):
    """The requested knowledge source cannot be used (not implemented, unreachable, broken).

    The executive decides whether that is bad input (exit 2) or a reason to
    fall back to the embedded graph; the classifier never falls back silently.
    """


class KnowledgeGraphError(OntologyError):
    """The embedded knowledge graph could not be read (missing or malformed Turtle)."""
