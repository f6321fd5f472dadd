"""The README stays an entry point and every link in it and in the docs index leads somewhere."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LINK = re.compile(r'\]\(([^)#\s]+\.md)(?:#([^)\s]+))?\)')
#: The README holds purpose, commands, demo, layout and one paragraph per tool; the rest is docs/.
README_MAX_BYTES = 12_000


def _anchor(heading: str) -> str:
    """GitHub's anchor of a Markdown heading: lower case, punctuation dropped, spaces to '-'."""
    text = re.sub(r'[^\w\- ]', '', heading.strip().lower())
    return text.replace(' ', '-')


def _anchors(page: Path) -> set[str]:
    return {
        _anchor(line.lstrip('#')) for line in page.read_text().splitlines() if line.startswith('#')
    }


def test_anchor_rule() -> None:
    assert (
        _anchor(' Running one offline (`suspension-sim`)') == 'running-one-offline-suspension-sim'
    )
    assert _anchor('The speed from a bag') == 'the-speed-from-a-bag'


def test_readme_is_short() -> None:
    size = len((ROOT / 'README.md').read_bytes())
    assert size <= README_MAX_BYTES, f'README.md is {size} bytes; move detail to docs/'


@pytest.mark.parametrize('page', ['README.md', 'docs/README.md'])
def test_every_link_resolves(page: str) -> None:
    source = ROOT / page
    links = LINK.findall(source.read_text())
    assert links, f'{page} links to no document'
    for target, anchor in links:
        path = (source.parent / target).resolve()
        assert path.is_file(), f'{page} links to {target}, which does not exist'
        if anchor:
            assert anchor in _anchors(path), f'{page} links to {target}#{anchor}: no such heading'


def test_docs_index_lists_every_document() -> None:
    index = (ROOT / 'docs' / 'README.md').read_text()
    listed = {target for target, _ in LINK.findall(index)}
    pages = {str(p.relative_to(ROOT / 'docs')) for p in (ROOT / 'docs').rglob('*.md')} - {
        'README.md'
    }
    assert pages - listed == set(), f'docs/README.md does not list {sorted(pages - listed)}'
