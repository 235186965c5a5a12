#!/usr/bin/env python3
"""Fails on a broken link of the guide or the README, in the built book and in the Markdown.

mdBook checks no links itself. This script checks, offline:
- in the built book (docs/guide/book/): every relative href and src names a file of the book,
  and every #fragment an id of the page it points to;
- in the Markdown as GitHub shows it (README.md, CONTRIBUTING.md, docs/guide/src/*.md): every
  relative link names a file of the repository, and a #fragment into a Markdown file one of
  its headings (GitHub's anchors);
- in both, every link into this repository on GitHub (https://github.com/forage-sim/forage/
  blob|edit|tree/main/PATH) names a file of the working tree, since those cannot be fetched here.

Usage: python3 tests/docs/check-links.py [BOOK_DIR], from the repository's root, after
`mdbook build docs/guide`.
"""

import html.parser
import pathlib
import re
import sys
import urllib.parse

ROOT = pathlib.Path(__file__).resolve().parents[2]
REPOSITORY = re.compile(r"https://github\.com/forage-sim/forage/(?:blob|edit|tree)/main/([^#?]*)")


class Links(html.parser.HTMLParser):
    """The hrefs, srcs and ids of one HTML page."""

    def __init__(self):
        super().__init__()
        self.links, self.ids = [], set()

    def handle_starttag(self, tag, attrs):
        for name, value in attrs:
            if name in ("href", "src") and value is not None:
                self.links.append(value)
            if name in ("id", "name") and value is not None:
                self.ids.add(value)


def parsed(page, cache={}):
    if page not in cache:
        links = Links()
        links.feed(page.read_text(errors="replace"))
        cache[page] = links
    return cache[page]


def check_repository_link(url, where, problems):
    match = REPOSITORY.match(url)
    if match and not (ROOT / urllib.parse.unquote(match.group(1))).exists():
        problems.append(f"{where}: {url} names no file of the repository")


def check_book(book, problems):
    pages = sorted(book.rglob("*.html"))
    if not pages:
        problems.append(f"{book}: no HTML pages (run `mdbook build docs/guide` first)")
    for page in pages:
        where = page.relative_to(book)
        for link in parsed(page).links:
            check_repository_link(link, where, problems)
            parts = urllib.parse.urlsplit(link)
            if parts.scheme or parts.netloc or link.startswith("javascript:"):
                continue
            target = (page.parent / urllib.parse.unquote(parts.path)).resolve() if parts.path else page
            if parts.path and not target.exists():
                problems.append(f"{where}: {link}: no such file in the book")
                continue
            if target.is_dir():
                target = target / "index.html"
            if parts.fragment and target.suffix == ".html" and parts.fragment not in parsed(target).ids:
                problems.append(f"{where}: {link}: no id `{parts.fragment}` in {target.name}")


def github_anchors(markdown):
    """The anchors GitHub gives a Markdown file's headings."""
    anchors, seen, fenced = set(), {}, False
    for line in markdown.splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
        match = None if fenced else re.match(r"#{1,6}\s+(.*?)\s*#*\s*$", line)
        if match:
            text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", match.group(1))
            slug = re.sub(r"[^\w\- ]", "", text.lower().replace("`", "")).replace(" ", "-")
            count = seen.get(slug, 0)
            seen[slug] = count + 1
            anchors.add(slug if count == 0 else f"{slug}-{count}")
    return anchors


def check_markdown(path, problems):
    text = path.read_text()
    text_without_code = re.sub(r"```.*?```", "", text, flags=re.S)
    text_without_code = re.sub(r"`[^`\n]*`", "", text_without_code)
    where = path.relative_to(ROOT)
    for link in re.findall(r"\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)", text_without_code):
        check_repository_link(link, where, problems)
        parts = urllib.parse.urlsplit(link)
        if parts.scheme or parts.netloc:
            continue
        # GitHub resolves a link from where the file is shown, a symbolic link's own folder.
        target = (path.parent / urllib.parse.unquote(parts.path)) if parts.path else path
        if not target.exists():
            problems.append(f"{where}: {link}: no such file")
        elif parts.fragment and target.suffix == ".md" and parts.fragment not in github_anchors(target.read_text()):
            problems.append(f"{where}: {link}: no heading with the anchor `{parts.fragment}`")


def main():
    book = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "guide" / "book"
    problems = []
    check_book(book, problems)
    for path in [ROOT / "README.md", ROOT / "CONTRIBUTING.md", *sorted((ROOT / "docs" / "guide" / "src").glob("*.md"))]:
        if path.exists():
            check_markdown(path, problems)
    for problem in problems:
        print(problem, file=sys.stderr)
    if problems:
        sys.exit(f"{len(problems)} broken links")
    print(f"links: every link of {book.relative_to(ROOT) if book.is_relative_to(ROOT) else book} and of the Markdown resolves")


if __name__ == "__main__":
    main()
