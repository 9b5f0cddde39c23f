"""A lab's lecture text as HTML with its maths typeset as MathML (served offline).

A `LabSpec.text` is markdown with LaTeX between ``$...$`` (inline) and ``$$...$$``
(display, numbered with ``\\tag{5.11}``). viser's markdown widget has no maths, so
the page shows the text through ``gui.add_html``: the LaTeX goes to MathML in pure
Python (latex2mathml), which Chromium and Firefox render natively, the rest to HTML
(markdown-it, raw HTML in the text is escaped). Nothing is fetched: no script, no
font, no CDN.

Layout inside the panel: text wraps; a display equation sits in a row with its
number at the right edge, and an equation wider than the panel scrolls sideways
inside its own box (the number stays visible); code blocks scroll likewise.

Maths inside code (fenced blocks and `inline code`) is left as it is written; a
``\\$`` is a literal dollar sign. LaTeX that latex2mathml cannot convert is shown
as code (the page still opens; `math_failures` lists them for the tests).

>>> html = lecture_html(r"Torque $\\tau = J^T F$ and $$\\dot x = J \\dot q \\tag{3.4}$$")
>>> "<math" in html and "(3.4)" in html and "$" not in html
True
"""

from __future__ import annotations

import html as _html
import re
from functools import lru_cache

import latex2mathml.converter
from markdown_it import MarkdownIt

__all__ = ["STYLE", "lecture_html", "math_failures", "mathml"]

#: CSS of the typeset text (class names prefixed ``al-``: the page's own styles stay).
STYLE = """<style>
.al-text{font-size:13.5px;line-height:1.45;overflow-wrap:anywhere;padding:0 10px}
.al-text h1,.al-text h2,.al-text h3{font-size:15px;margin:.6em 0 .3em;line-height:1.25}
.al-text p{margin:.35em 0}
.al-text ul,.al-text ol{margin:.3em 0;padding-left:1.3em}
.al-text pre{overflow-x:auto;background:#f6f7f9;padding:4px 6px;border-radius:4px;
 font-size:12px;margin:.4em 0}
.al-text code{font-size:12px}
.al-text table{border-collapse:collapse;display:block;overflow-x:auto;max-width:100%}
.al-text th,.al-text td{border:1px solid #dee2e6;padding:1px 6px}
.al-text math{font-size:1.08em}
.al-eq{display:flex;align-items:center;gap:.5em;margin:.45em 0}
.al-eqm{flex:1 1 auto;min-width:0;overflow-x:auto;overflow-y:hidden;padding:2px 0}
.al-eqn{flex:0 0 auto;color:#495057;font-size:12.5px}
.al-bad{color:#c92a2a}
</style>"""

_MD = MarkdownIt("commonmark", {"html": False}).enable("table")
_CODE = re.compile(r"(```.*?```|~~~.*?~~~|`[^`\n]*`)", re.S)
_DISPLAY = re.compile(r"(?<!\\)\$\$(.+?)(?<!\\)\$\$", re.S)
_INLINE = re.compile(r"(?<![\\$])\$(?=\S)([^$\n]+?)(?<=[^\s\\])\$(?!\d)")
_TAG = re.compile(r"\\tag\*?\{([^{}]*)\}")
_HOLE = "ALMATH{}X"
#: operator names (\sin, \det, ...): latex2mathml writes them as plain <mi>, which the
#: browser sets flush against their neighbours ("Mglsinq"); LaTeX's thin spaces around
#: them, none before an opening parenthesis
_OPERATOR = re.compile(r"<mi>(sin|cos|tan|cot|sec|csc|arcsin|arccos|arctan|sinh|cosh|tanh|"
                       r"exp|log|ln|lg|det|dim|ker|max|min|sup|inf|lim|arg|deg|sgn|"
                       r"Pr|gcd)</mi>(<mo stretchy=\"false\">&#x00028;)?")
_THIN = '<mspace width="0.167em" />'
_UNKNOWN = re.compile(r"<m[ion]>\\")


@lru_cache(maxsize=512)
def mathml(latex: str, display: bool = False) -> tuple[str, bool]:
    """(MathML of ``latex``, ok): ok is False if latex2mathml failed (then the LaTeX
    is shown as code) or left a command it does not know as text.

    >>> mathml(r"\\frac{1}{T}")[0].startswith('<math xmlns="http://www.w3.org/1998/Math/MathML"')
    True
    """
    try:
        out = latex2mathml.converter.convert(latex.strip(),
                                             display="block" if display else "inline")
        out = _OPERATOR.sub(lambda m: f"{_THIN}<mi>{m.group(1)}</mi>"
                            + (m.group(2) or _THIN), out)
        return out, _UNKNOWN.search(out) is None  # an unknown command stays as "\\name"
    except Exception:  # latex2mathml raises its own errors and plain ones
        return f'<code class="al-bad">{_html.escape(latex.strip())}</code>', False


def _display(latex: str) -> str:
    tag = _TAG.search(latex)
    body, _ = mathml(_TAG.sub("", latex), display=True)
    number = f'<span class="al-eqn">({_html.escape(tag.group(1))})</span>' if tag else ""
    return f'<div class="al-eq"><div class="al-eqm">{body}</div>{number}</div>'


def _cut(text: str) -> tuple[str, list[str]]:
    """The text with every formula outside code replaced by a hole, and the holes' HTML."""
    holes: list[str] = []

    def hole(html_: str) -> str:
        holes.append(html_)
        return _HOLE.format(len(holes) - 1)

    parts = _CODE.split(text)
    for k in range(0, len(parts), 2):  # the even parts are outside code
        # a display formula stays where it is in the markdown (a list item keeps it: the
        # browser closes the paragraph around its block, not the list)
        s = _DISPLAY.sub(lambda m: hole(_display(m.group(1))), parts[k])
        parts[k] = _INLINE.sub(lambda m: hole(mathml(m.group(1))[0]), s)
    return "".join(parts), holes


@lru_cache(maxsize=64)
def lecture_html(text: str) -> str:
    """The typeset HTML of a lecture text (markdown with LaTeX), styles included.

    >>> print(lecture_html("**k** = 20 N m/rad").split("</style>")[1])
    <div class="al-text"><p><strong>k</strong> = 20 N m/rad</p>
    </div>
    """
    cut, holes = _cut(text)
    body = _MD.render(cut)
    for k, piece in enumerate(holes):
        name = _HOLE.format(k)
        body = body.replace(f"<p>{name}</p>", piece).replace(name, piece)
    return f'{STYLE}<div class="al-text">{body}</div>'


def math_failures(text: str) -> list[str]:
    """The formulas of ``text`` latex2mathml could not convert (empty: all typeset).

    >>> math_failures(r"fine $a^2$, unknown $\\foo{x}$")
    ['\\\\foo{x}']
    """
    cut_code = "".join(_CODE.split(text)[::2])
    found = [_TAG.sub("", m) for m in _DISPLAY.findall(cut_code)]
    rest = _DISPLAY.sub(" ", cut_code)
    found += _INLINE.findall(rest)
    return [f for f in found if not mathml(f, display=True)[1]]
