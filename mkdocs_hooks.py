"""MkDocs hook: render the Sphinx roles in the docstrings (``:func:`name```) as plain code.

The docstrings are Google style with Sphinx cross-reference roles, which help() and IDEs show as text;
mkdocstrings renders the role's name literally in front of the code (``:func:<code>simulate</code>``).
This drops the role and keeps the code (for ``~a.b.c`` only ``c``, as Sphinx shows it).
"""

from __future__ import annotations

import re
from typing import Any

ROLE = re.compile(r":(?:py:)?(?:mod|func|class|meth|data|attr|obj|exc|const|ref):<code>(~?)\.?([^<]*)</code>")


def _code(match: re.Match[str]) -> str:
    short, name = match.groups()
    return f"<code>{name.rsplit('.', 1)[-1] if short else name}</code>"  # Sphinx's ~: the last part only


def on_page_content(html: str, **kwargs: Any) -> str:
    return ROLE.sub(_code, html)
