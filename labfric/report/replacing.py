"""``replaced``: matplotlib methods swapped for a drawing shortcut's own for the length of a context.

The drawing shortcuts (``shortcuts``, ``shortcuts_text``, ``shortcuts_svg``) each replace a
matplotlib internal only while a report figure is measured and drawn, and put the original back
after it, also when the drawing fails, so matplotlib is itself again outside the report. One
definition for the three modules (``shortcuts`` imports the other two, so it cannot live there).
"""

from __future__ import annotations

from contextlib import contextmanager


@contextmanager
def replaced(owner, **attributes):
    """``owner``'s attributes replaced for the context, the originals put back after it (also when a
    drawing fails)."""
    originals = {name: getattr(owner, name) for name in attributes}
    for name, value in attributes.items():
        setattr(owner, name, value)
    try:
        yield
    finally:
        for name, value in originals.items():
            setattr(owner, name, value)
