"""The documentation points only at things the repository has.

Every picture `![..](path)` and every relative link in README.md and
docs/CONTRACT.md must name a file (or folder) of this repository that exists
and is tracked by git: an ignored picture is broken in every clone. In-page
links (`#section`) must name a heading of the same page. The report schema in
docs/ must be a valid JSON Schema, and the contract's example report must
satisfy it.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import jsonschema
import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCUMENTS = ("README.md", "docs/CONTRACT.md")
SCHEMA = ROOT / "docs" / "schema" / "run-report.schema.json"

FENCE = re.compile(r"^(```|~~~).*?^\1[ \t]*$", re.MULTILINE | re.DOTALL)
CODE_SPAN = re.compile(r"`[^`\n]*`")
LINK = re.compile(r"(!?)\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
HEADING = re.compile(r"^#{1,6}\s+(.+?)\s*#*\s*$", re.MULTILINE)
SCHEME = re.compile(r"^[a-zA-Z][a-zA-Z0-9+.-]*:")


def _prose(text: str) -> str:
    """The text without fenced code blocks and code spans (no links live there)."""
    return CODE_SPAN.sub("", FENCE.sub("", text))


def links(document: str) -> list[tuple[bool, str]]:
    """(is_image, target) for every markdown link and image of a document."""
    text = (ROOT / document).read_text(encoding="utf-8")
    return [(bang == "!", target) for bang, target in LINK.findall(_prose(text))]


def slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to '-'."""
    text = CODE_SPAN.sub(lambda m: m.group(0).strip("`"), heading).lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def _in_git_checkout() -> bool:
    if shutil.which("git") is None:
        return False
    done = subprocess.run(
        ["git", "rev-parse", "--is-inside-work-tree"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=30,
    )
    return done.returncode == 0 and done.stdout.strip() == "true"


def _local_targets() -> list[tuple[str, bool, str, Path]]:
    """(document, is_image, target as written, resolved path) of every link to a file."""
    found = []
    for document in DOCUMENTS:
        base = (ROOT / document).parent
        for is_image, target in links(document):
            if SCHEME.match(target) or target.startswith("#"):
                continue
            path = target.split("#", 1)[0].split("?", 1)[0]
            found.append((document, is_image, target, (base / path).resolve()))
    return found


def test_the_documents_have_the_links_we_check() -> None:
    """Guards the parser: the README's pictures and its pointer to the contract are seen."""
    readme = links("README.md")
    images = [t for is_image, t in readme if is_image]
    assert {
        "docs/tree-cleanup-inserted.png",
        "docs/kitchen-abort.png",
        "docs/kitchen-end.png",
        "docs/kitchen-gui.png",
    } <= set(images)
    assert "docs/CONTRACT.md" in [t for is_image, t in readme if not is_image]
    contract = [t for _, t in links("docs/CONTRACT.md")]
    assert "schema/run-report.schema.json" in contract


@pytest.mark.parametrize(
    ("document", "is_image", "target", "path"),
    _local_targets(),
    ids=lambda v: v if isinstance(v, str) else None,
)
def test_linked_file_exists_in_the_repository(
    document: str, is_image: bool, target: str, path: Path
) -> None:
    what = "picture" if is_image else "link"
    assert path.is_relative_to(ROOT), f"{document}: {what} {target!r} leaves the repository"
    assert path.exists(), f"{document}: {what} {target!r} names nothing: {path}"
    if is_image:
        assert path.is_file(), f"{document}: picture {target!r} is not a file"


def test_linked_files_are_tracked_by_git() -> None:
    if not _in_git_checkout():
        # a source tarball cannot tell; CI always runs from a clone, where it must
        assert not os.environ.get("CI"), "CI runs outside a git checkout: cannot check"
        pytest.skip("not a git checkout")
    untracked = []
    for document, is_image, target, path in _local_targets():
        if not path.is_relative_to(ROOT) or not path.exists():
            continue  # reported by the test above
        done = subprocess.run(
            ["git", "ls-files", "--error-unmatch", "--", str(path.relative_to(ROOT))],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=30,
        )
        if done.returncode != 0:
            untracked.append(f"{document}: {'picture' if is_image else 'link'} {target!r}")
    assert not untracked, (
        "not tracked by git (ignored by .gitignore, or never added), so "
        f"broken in every clone: {untracked}"
    )


@pytest.mark.parametrize("document", DOCUMENTS)
def test_in_page_links_name_a_heading(document: str) -> None:
    text = (ROOT / document).read_text(encoding="utf-8")
    anchors = {slug(h) for h in HEADING.findall(FENCE.sub("", text))}
    missing = [t for _, t in links(document) if t.startswith("#") and t[1:] not in anchors]
    assert not missing, f"{document}: no heading for {missing} (headings: {sorted(anchors)})"


def _schema() -> dict:
    return json.loads(SCHEMA.read_text(encoding="utf-8"))


def test_report_schema_is_a_valid_json_schema() -> None:
    schema = _schema()
    assert schema.get("$schema") == "https://json-schema.org/draft/2020-12/schema"
    jsonschema.validators.validator_for(schema).check_schema(schema)
    jsonschema.Draft202012Validator.check_schema(schema)


def test_contract_json_examples_parse_and_the_report_example_is_valid() -> None:
    text = (ROOT / "docs" / "CONTRACT.md").read_text(encoding="utf-8")
    blocks = re.findall(r"^```json[ \t]*\n(.*?)^```[ \t]*$", text, re.MULTILINE | re.DOTALL)
    examples = [json.loads(block) for block in blocks]
    reports = [e for e in examples if isinstance(e, dict) and "outcome" in e]
    assert reports, "docs/CONTRACT.md has no example run report"
    validator = jsonschema.Draft202012Validator(_schema())
    for report in reports:
        errors = [
            f"{'/'.join(map(str, e.path)) or '(top)'}: {e.message}"
            for e in validator.iter_errors(report)
        ]
        assert not errors, errors


def test_the_schema_lists_exactly_the_reason_codes_of_the_code() -> None:
    from executive.outcome import ReasonCode

    schema = json.loads((ROOT / "docs" / "schema" / "run-report.schema.json").read_text())
    assert schema["$defs"]["reason"]["properties"]["code"]["enum"] == [c.value for c in ReasonCode]
    contract = (ROOT / "docs" / "CONTRACT.md").read_text(encoding="utf-8")
    missing = [c.value for c in ReasonCode if f"`{c.value}`" not in contract]
    assert not missing, f"docs/CONTRACT.md does not list the reason codes {missing}"
