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
KINEMATICS = Path(__file__).parent / "data" / "thesis_section_2_5_kinematics.md"
# Section 2.5: "l1 = l6, l2 = l5, lc1 = lc6, lc2 = lc5 by the robot's symmetry"; l7 is the
# swing foot's l0 (the frame 0T_P2 is (2.5)'s sole, l0 lower).
SWING = {"l5": "l2", "l6": "l1", "l7": "l0"}

_TOKEN = re.compile(r"""
    (?P<space>\s+|&|\\quad|\\\\)
  | (?P<jdot>\\dot\{j\}_\{vc(?P<jdn>\d+)\})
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
        for k in ("space", "jdot", "dot", "inertia", "lc", "sym", "g0", "gref", "trig", "bare", "num", "pow", "op"):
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
        elif kind == "jdot":
            text = f"j_vc{m.group('jdn')}"
            names[text] = sp.Symbol(text)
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
            names[text] = A[text] if text.startswith("A") else P[SWING.get(text, text)]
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


_MATRIX = re.compile(r"(\{\}\^0\\mathbf\{[Tr]\}_(?:\{P2\}|\w)|\\mathbf\{J\}_\{(?:vc|\\omega c)\d\})\s*&=\s*"
                     r"(?:\\left\[)?\\begin\{(bmatrix|array)\}(?:\{[^}]*\})?(.*?)\\end\{\2\}", re.S)
_POSE = re.compile(r"&= \\left\[\\begin\{array\}\{ccc\|c\}(.*?)\\end\{array\} \\right\] \\quad \((2\.[15])\)", re.S)
_J_DEF = re.compile(r"^j_\{vc(\d+)\} &= (.*?)(?: \\\\)?$", re.M)


def _cells(body: str) -> sp.Matrix:
    rows = [r.replace("\\hline", "").strip() for r in body.split("\\\\")]
    return sp.Matrix([[parse(cell) for cell in row.split("&")] for row in rows if row])


# The print's one unreadable symbol here, read as docs/errata.md's row on (2.1) says.
readings = {"2.1": ("l_b s_{12}", "l_2s_{12}")}


@functools.cache
def printed_kinematics() -> dict[str, sp.Matrix]:
    """The printed matrices of the kinematics file, by label: ``T_1``, ``T_2``, ``T_3``,
    ``T_m``, ``T_5``, ``T_6``, ``T_P2`` (4 x 4), ``r_1`` .. ``r_P2`` labelled alike (4 x 1), ``J_vc1`` .. ``J_vc7`` and
    ``J_wc1`` .. ``J_wc7`` (3 x 7; J_vc6 and J_vc7 name the printed j_vc as symbols),
    ``H_m`` and ``H_P2`` (the poses (2.1), its ``l_b`` read as ``l_2``, and (2.5)), and ``j_vc1`` .. ``j_vc10`` (1 x 1)."""
    text = KINEMATICS.read_text(encoding="utf-8")
    out: dict[str, sp.Matrix] = {}
    for label, _, body in _MATRIX.findall(text):
        m = re.search(r"\\mathbf\{([Tr])\}_\{?(P2|\w)\}?$", label)
        if m:
            name = f"{m.group(1)}_{m.group(2)}"
        else:
            m = re.search(r"\{(vc|\\omega c)(\d)\}", label)
            name = f"J_{'vc' if m.group(1) == 'vc' else 'wc'}{m.group(2)}"
        out[name] = _cells(body)
    for body, number in _POSE.findall(text):
        out[{"2.1": "H_m", "2.5": "H_P2"}[number]] = _cells(body.replace(*readings.get(number, ("", ""))))
    for n, rhs in _J_DEF.findall(text):
        out[f"j_vc{n}"] = sp.Matrix([[parse(rhs)]])
    return out
