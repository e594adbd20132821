"""Replace one marked section of a Markdown page, keeping everything else (for the scripts
that write their measured tables into ``docs/``)."""

from __future__ import annotations

from pathlib import Path


def write_section(doc: Path, name: str, text: str, title: str) -> None:
    """Put ``text`` between ``<!-- NAME:begin -->`` and ``<!-- NAME:end -->`` in ``doc``.

    The markers are appended (to a new page headed ``title`` if ``doc`` does not exist)
    when they are not there yet.
    """
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    doc.parent.mkdir(parents=True, exist_ok=True)
    page = doc.read_text() if doc.exists() else f"# {title}\n"
    block = f"{begin}\n{text}\n{end}"
    if begin in page and end in page:
        head, rest = page.split(begin, 1)
        page = head + block + rest.split(end, 1)[1]
    else:
        page = page.rstrip() + "\n\n" + block + "\n"
    doc.write_text(page)
