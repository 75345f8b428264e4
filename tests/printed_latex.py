"""The printed equations of section 2.5, read from the thesis's own text into sympy.

``tests/data/thesis_section_2_5.md`` holds the printed H(q), C(q, qd), Christoffel
symbols and g(q) verbatim (typos kept). This module parses that LaTeX subset
(juxtaposition is multiplication; ``c_{235}`` is cos(q2 + q3 + q5), ``s_4`` is sin q4;
``I_{yy1}``, ``m_1``, ``l_{c2}``, ``A_3``, ``g_0`` are the thesis's symbols) without
importing the code under test, so that a transcription in ``biped_pin/thesis`` can be
compared with the print symbolically. Also: :func:`laurent`, an exact zero test for
trigonometric polynomials in the joint angles.
"""

from __future__ import annotations

import functools
import re
from pathlib import Path

import sympy as sp

from tests.derivation import P, Q

QD = sp.symbols("qd1:8")
A = {f"A{i}": sp.Symbol(f"A{i}") for i in (1, 2, 3)}
L_TYPO = sp.Symbol("l")  # the bare 'l' of the printed c_713 ("l - 2s_{67}")
SOURCE = Path(__file__).parent / "data" / "thesis_section_2_5.md"

_TOKEN = re.compile(r"""
    (?P<space>\s+|&|\\quad|\\\\)
  | (?P<dot>\\dot\{q\}_(?P<dotn>\d))
  | (?P<inertia>I_\{yy(?P<inn>\d)\})
  | (?P<lc>l_\{c(?P<lcn>\d)\})
  | (?P<sym>(?P<symk>[mlA])_(?:\{(?P<symb>\d)\}|(?P<syms>\d)))
  | (?P<g0>g_(?:0|\{0\}))
  | (?P<gref>g\((?P<grefn>\d)\))
  | (?P<trig>(?P<trigk>[cs])_(?:\{(?P<trigb>\d+)\}|(?P<trigs>\d)))
  | (?P<bare>l(?![_a-z]))
  | (?P<num>\d+)
  | (?P<pow>\^(?:\{(?P<powb>\d)\}|(?P<pows>\d)))
  | (?P<op>[-+()])
""", re.VERBOSE)


def _angle(digits: str) -> sp.Expr:
    return sum(Q[int(d) - 1] for d in digits)


def parse(rhs: str, christoffel: bool = False) -> sp.Expr:
    """The sympy expression of one printed right-hand side. With ``christoffel``,
    ``c_{kji}`` (three digits) is the Christoffel symbol ``K_kji`` (as in the
    printed c(i, j)); otherwise every ``c_{...}`` is a cosine. ``g(i)`` becomes the
    symbol ``G_i``.
    """
    out: list[str] = []
    names: dict[str, sp.Expr] = {}
    prev_operand = False
    pos = 0
    while pos < len(rhs):
        m = _TOKEN.match(rhs, pos)
        if m is None:
            raise ValueError(f"cannot read {rhs[pos:pos + 20]!r} in {rhs!r}")
        pos = m.end()
        kind = None
        for k in ("space", "dot", "inertia", "lc", "sym", "g0", "gref", "trig", "bare", "num", "pow", "op"):
            if m.group(k) is not None:
                kind = k
                break
        if kind == "space":
            continue
        if kind == "pow":
            out.append(f"**{m.group('powb') or m.group('pows')}")
            continue
        if kind == "op":
            tok = m.group("op")
            if tok == "(" and prev_operand:
                out.append("*")
            out.append(tok)
            prev_operand = tok == ")"
            continue
        if kind == "num":
            text = m.group("num")
        elif kind == "dot":
            text = f"qd{m.group('dotn')}"
            names[text] = QD[int(m.group("dotn")) - 1]
        elif kind == "inertia":
            text = f"Iyy{m.group('inn')}"
            names[text] = P[text]
        elif kind == "lc":
            text = f"lc{m.group('lcn')}"
            names[text] = P[text]
        elif kind == "sym":
            text = m.group("symk") + (m.group("symb") or m.group("syms"))
            names[text] = A[text] if text.startswith("A") else P[text]
        elif kind == "g0":
            text = "g0"
            names[text] = P[text]
        elif kind == "gref":
            text = f"G_{m.group('grefn')}"
            names[text] = sp.Symbol(text)
        elif kind == "bare":
            text = "l"
            names[text] = L_TYPO
        else:  # trig
            digits = m.group("trigb") or m.group("trigs")
            if christoffel and m.group("trigk") == "c" and len(digits) == 3:
                text = f"K_{digits}"
                names[text] = sp.Symbol(text)
            else:
                text = f"{m.group('trigk')}_{digits}"
                names[text] = (sp.cos if m.group("trigk") == "c" else sp.sin)(_angle(digits))
        if prev_operand:
            out.append("*")
        out.append(text)
        prev_operand = True
    return sp.sympify("".join(out) or "0", locals=names)


_LABEL = re.compile(r"^\s*\$*\s*(h\(\d, \d\)|c\(\d, \d\)|g\(\d\)|c_\{\d{3}\}|A_\d)\s*&?=\s*(?!\s*\\(?:cos|sin))(.*)$")


@functools.cache
def printed_equations() -> tuple[tuple[str, str], ...]:
    """Every printed equation of the file, in order, as (label, LaTeX right-hand side):
    labels like ``h(1, 2)``, ``c(5, 6)``, ``c_{211}``, ``g(3)`` (repeats kept)."""
    found: list[list[str]] = []
    for line in SOURCE.read_text(encoding="utf-8").splitlines():
        body = line.replace("\\begin{aligned}", "").replace("\\end{aligned}", "").strip()
        m = _LABEL.match(body)
        if m:
            found.append([m.group(1), m.group(2)])
        elif body.startswith("&\\quad") and found:
            found[-1][1] += " " + body
    cleaned = []
    for label, rhs in found:
        rhs = rhs.replace("$$", "").strip()
        rhs = re.sub(r"\\\\\s*$", "", rhs.strip())
        rhs = re.sub(r"\\\\\s*&\\quad", " ", rhs)
        cleaned.append((label, rhs.strip()))
    return tuple(cleaned)


def laurent(expr: sp.Expr) -> sp.Expr:
    """``expr`` with every sin and cos of an integer combination of the joint angles
    written through z_i = exp(i q_i), expanded: a trigonometric polynomial is
    identically zero exactly when this is 0 (no simplification heuristics)."""
    z = sp.symbols("z1:8")

    def e(arg: sp.Expr) -> sp.Expr:
        out = sp.Integer(1)
        for monomial, coeff in sp.Poly(arg, *Q).as_dict().items():
            if sum(monomial) != 1 or not coeff.is_integer:
                raise ValueError(f"{arg} is not an integer combination of joint angles")
            out *= z[monomial.index(1)] ** int(coeff)
        return out

    expr = sp.sympify(expr).replace(sp.cos, lambda a: (e(a) + 1 / e(a)) / 2)
    expr = expr.replace(sp.sin, lambda a: (e(a) - 1 / e(a)) / (2 * sp.I))
    return sp.expand(expr)
