"""Figure titles that fit their figure: each line wrapped at a width in characters (matplotlib does not wrap)."""

from __future__ import annotations

import textwrap


def wrap_title(text: str, width_chars: int) -> str:
    """``text`` with each of its lines wrapped at ``width_chars`` characters (the line breaks it has are kept)."""
    return "\n".join(textwrap.fill(line, width_chars, break_on_hyphens=False) or line for line in text.split("\n"))
