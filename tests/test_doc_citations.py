"""Citations of the documentation must resolve inside the repository.

Docstrings, scene files, the validation report and the docs cite the model and scene pages as
``docs/<page>.md#<anchor>`` (or the bare ``docs/<page>.md``).  These tests walk every text file
that git knows of (tracked, or new and not ignored: .py, .toml, .md, .txt, .csv) and check that

* each cited page exists and each cited anchor is defined in it (an explicit ``id="..."`` or
  the GitHub slug of a heading);
* relative Markdown links between pages under ``docs/`` resolve the same way;
* no file still sends a reader to the reference notes that live outside the repository.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import unicodedata
from functools import cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SUFFIXES = (".py", ".toml", ".md", ".txt", ".csv")
CITATION = re.compile(r"(?<![\w/.-])(docs/[\w./-]*?\.md)(?:#([A-Za-z0-9_-]+))?")
MD_LINK = re.compile(r"\]\((?!https?:|mailto:)([^)\s#]*\.md)?(?:#([A-Za-z0-9_-]+))?\)")
EXPLICIT_ID = re.compile(r"""\bid\s*=\s*["']([^"']+)["']""")
HEADING = re.compile(r"^\s{0,3}#{1,6}\s+(.*?)\s*#*\s*$")
#: names of the reference notes kept outside the repository (built so that this file does
#: not match itself)
OUTSIDE = tuple(stem + ".md" for stem in ("MODEL", "SCENES"))


def _git_files() -> list[str]:
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout: the file list comes from git")
    out = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"],
                         cwd=ROOT, capture_output=True, text=True, check=True).stdout
    return sorted({f for f in out.splitlines()
                   if f.endswith(SUFFIXES) and (ROOT / f).is_file()})


@cache
def _text_files() -> tuple[tuple[str, str], ...]:
    files = []
    for name in _git_files():
        try:
            files.append((name, (ROOT / name).read_text(encoding="utf-8")))
        except UnicodeDecodeError:
            continue
    return tuple(files)


def github_slug(heading: str) -> str:
    """GitHub's anchor for a Markdown heading: lower case, punctuation dropped, spaces -> '-'.

    Examples
    --------
    >>> github_slug("M7.2 The dashpot from a coefficient of restitution")
    'm72-the-dashpot-from-a-coefficient-of-restitution'
    >>> github_slug("S1 — De Blasio & Crosta (2015): granular mass")
    's1--de-blasio--crosta-2015-granular-mass'
    """
    text = re.sub(r"<[^>]+>", "", heading).strip().lower()
    kept = "".join(c for c in text
                   if c in " -_" or unicodedata.category(c)[0] in ("L", "N"))
    return kept.replace(" ", "-")


@cache
def anchors(page: Path) -> frozenset[str]:
    """Anchors defined in a Markdown page: explicit ids and heading slugs (with GitHub's
    ``-1``, ``-2`` suffixes for repeated headings)."""
    found: set[str] = set()
    seen: dict[str, int] = {}
    in_code = False
    for line in page.read_text(encoding="utf-8").splitlines():
        if line.lstrip().startswith("```"):
            in_code = not in_code
            continue
        if in_code:
            continue
        found.update(EXPLICIT_ID.findall(line))
        m = HEADING.match(line)
        if m:
            slug = github_slug(m.group(1))
            n = seen.get(slug, 0)
            seen[slug] = n + 1
            found.add(slug if n == 0 else f"{slug}-{n}")
    return frozenset(found)


def _check(target: Path, anchor: str | None, where: str, shown: str) -> str | None:
    if not target.is_file():
        return f"{where}: {shown}: no such file in the repository"
    if anchor and anchor not in anchors(target):
        page = target.relative_to(ROOT) if target.is_relative_to(ROOT) else target
        return f"{where}: {shown}: anchor '#{anchor}' is not defined in {page}"
    return None


def _lines(text: str):
    yield from enumerate(text.splitlines(), 1)


def test_cited_pages_and_anchors_exist():
    problems = []
    n_cited = 0
    for name, text in _text_files():
        for lineno, line in _lines(text):
            for m in CITATION.finditer(line):
                n_cited += 1
                page, anchor = m.group(1), m.group(2)
                shown = page + (f"#{anchor}" if anchor else "")
                bad = _check(ROOT / page, anchor, f"{name}:{lineno}", shown)
                if bad:
                    problems.append(bad)
    assert n_cited > 0, "no docs/<page>.md citation found: the scan itself is broken"
    assert not problems, "unresolved documentation citations:\n" + "\n".join(problems)


def test_relative_links_between_docs_resolve():
    problems = []
    for name, text in _text_files():
        if not (name.startswith("docs/") and name.endswith(".md")):
            continue
        here = (ROOT / name).parent
        in_code = False
        for lineno, line in _lines(text):
            if line.lstrip().startswith("```"):
                in_code = not in_code
            if in_code:
                continue
            for m in MD_LINK.finditer(line):
                rel, anchor = m.group(1), m.group(2)
                if rel is None and anchor is None:
                    continue
                target = (here / rel).resolve() if rel else ROOT / name
                shown = (rel or "") + (f"#{anchor}" if anchor else "")
                bad = _check(target, anchor, f"{name}:{lineno}", shown)
                if bad:
                    problems.append(bad)
    assert not problems, "broken links between docs pages:\n" + "\n".join(problems)


def test_no_reference_to_notes_outside_the_repository():
    problems = [f"{name}:{lineno}: {line.strip()[:120]}"
                for name, text in _text_files()
                for lineno, line in _lines(text)
                if any(ref in line for ref in OUTSIDE)]
    assert not problems, (
        "these lines cite reference notes that are not in the repository; cite "
        "docs/model.md#<anchor> or docs/scenes.md#<anchor> instead:\n" + "\n".join(problems))


def test_anchor_scan_sees_explicit_ids_and_headings(tmp_path):
    page = tmp_path / "p.md"
    page.write_text('<a id="sector-boost"></a>\n## M2. Boost\n## M2. Boost\n```\n# not a '
                    'heading\n```\n', encoding="utf-8")
    found = anchors(page)
    assert {"sector-boost", "m2-boost", "m2-boost-1"} <= found
    assert "not-a-heading" not in found
    assert _check(page, "missing", "x", "p.md#missing") is not None
    assert _check(page, "sector-boost", "x", "p.md#sector-boost") is None
