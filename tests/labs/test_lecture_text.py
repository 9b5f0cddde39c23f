"""Every lab's lecture text, presets and tasks, as the page shows them.

The maths is LaTeX between $...$ (inline) and $$...$$ (display, numbered with \\tag{}),
which the page typesets as MathML: each piece must convert with latex2mathml (the
converter the page uses) and leave no unknown command behind (latex2mathml copies
an unknown \\command into the MathML as text). No equation is left as a monospace
code block, every preset says what to look for, every lab has a short list of things
to try, every link to another lab leads to a lab that exists (not to the server's
"No such lab" page), and every lab module stays small (the machinery lives in app/).
"""

from __future__ import annotations

import inspect
import re

import pytest
from latex2mathml.converter import convert

import labs
from app.session import lab_ids, lab_spec

DISPLAY = re.compile(r"\$\$(.+?)\$\$", re.S)
INLINE = re.compile(r"\$(.+?)\$", re.S)


def maths(text: str) -> tuple[list[str], list[str], str]:
    """(display pieces, inline pieces, the prose left over)."""
    display = DISPLAY.findall(text)
    rest = DISPLAY.sub(" ", text)
    inline = INLINE.findall(rest)
    return display, inline, INLINE.sub(" ", rest)


@pytest.mark.parametrize("lab", lab_ids())
def test_the_maths_of_the_lecture_text_typesets(lab):
    text = lab_spec(lab).text
    display, inline, prose = maths(text)
    assert display, f"{lab}: no displayed equation"
    assert "$" not in prose, f"{lab}: an unbalanced $"
    for piece in display + inline:
        mathml = convert(piece)
        assert "\\" not in mathml, f"{lab}: unknown LaTeX command in {piece!r}"
    assert all("\\tag" not in piece for piece in inline)
    assert not [ln for ln in text.splitlines() if ln.startswith("    ") and ln.strip()], \
        f"{lab}: an equation left as a monospace block"


@pytest.mark.parametrize("lab", lab_ids())
def test_presets_say_what_to_look_for_and_tasks_say_what_to_try(lab):
    spec = lab_spec(lab)
    assert spec.presets and all(len(p.text) > 20 for p in spec.presets)
    assert 3 <= len(spec.tasks) <= 6 and all(0 < len(t) <= 100 for t in spec.tasks)


@pytest.mark.parametrize("lab", lab_ids())
def test_a_lab_module_stays_under_150_lines(lab):
    spec = lab_spec(lab)
    module = inspect.getmodule(spec.build)
    assert module is not None and module.__name__.startswith(labs.__name__)
    lines = inspect.getsource(module).count("\n")
    assert lines <= 150, f"{lab}: {lines} lines"


@pytest.mark.parametrize("lab", lab_ids())
def test_every_link_to_a_lab_leads_to_a_lab_that_exists(lab):
    """A lab of the catalogue still to be built (LABS.md §4) is named, not linked: the
    page's link would open the server's "No such lab" page."""
    spec = lab_spec(lab)
    texts = [spec.text, spec.summary, *(p.text for p in spec.presets), *spec.tasks]
    linked = {m for t in texts for m in re.findall(r"\(/labs/([^/)]+)/?\)", t)}
    assert linked <= set(lab_ids()), f"{lab}: links to missing labs {linked - set(lab_ids())}"
