"""Section 2.5 pinned exactly: the transcription against the thesis's own text, each
erratum against what the print really gets wrong, the corrections against the definition.

Three exact (symbolic) checks, where test_thesis.py's are numeric:

1. every printed h(i, j), g(i), c_kji and c(i, j) in ``biped_pin/thesis`` equals the
   equation parsed from the thesis's text (``tests/data/thesis_section_2_5.md``), so
   no transcription can drift;
2. for every erratum of kind "value", printed minus corrected equals the erratum's
   ``delta``, written in the thesis's notation: the errata say exactly what is wrong;
3. every corrected entry equals the independent derivation of tests/derivation.py
   (H from (2.62), g from (2.52), the Christoffel symbols from (2.58)).

An expression in the joint angles is compared by :func:`tests.printed_latex.laurent`,
an exact zero test (no simplification heuristics, no sample points).
"""

from __future__ import annotations

import pytest
import sympy as sp

from biped_pin.thesis import ERRATA, Terms, corrected_gc, corrected_h, printed_gc, printed_h
from tests import derivation as dv
from tests.printed_latex import QD, A, laurent, parse, printed_equations

# The print's one unreadable symbol, read as the errata's "notation" row says
# (c_713: "l - 2s_{67}" is l_2 s_{67}).
READINGS = {"c_{713}": ("l - 2s_{67}", "l_2s_{67}")}


class _SymbolParams:
    """Stands for BipedParams: the thesis's parameters as sympy symbols."""

    def symbols(self) -> dict[str, sp.Symbol]:
        return dict(dv.P)


class SymbolicTerms(Terms):
    """Terms on sympy symbols: the parameters, the joint angles, and A1, A2, A3 as
    symbols (as the print uses them) or, with ``expand_a``, by Terms's own definitions."""

    def __init__(self, expand_a: bool = False) -> None:
        super().__init__([0.0] * 7, _SymbolParams())  # type: ignore[arg-type]
        self.q = list(dv.Q)
        if not expand_a:
            self.A1, self.A2, self.A3 = A["A1"], A["A2"], A["A3"]

    def s(self, idx: str) -> sp.Expr:  # type: ignore[override]
        return sp.sin(sum(dv.Q[int(i) - 1] for i in idx))

    def c(self, idx: str) -> sp.Expr:  # type: ignore[override]
        return sp.cos(sum(dv.Q[int(i) - 1] for i in idx))


def _printed(prefix: str) -> dict[str, str]:
    """The printed right-hand sides whose label starts with ``prefix`` (first of repeats)."""
    out: dict[str, str] = {}
    for label, rhs in printed_equations():
        if label.startswith(prefix):
            if label in READINGS:
                old, new = READINGS[label]
                assert old in rhs, f"{label}: the reading {old!r} is not in the print"
                rhs = rhs.replace(old, new)
            out.setdefault(label, rhs)
    return out


A_DEFINED = {f"A{k[2]}": parse(rhs) for k, rhs in _printed("A_").items()}


def _zero(expr) -> bool:
    return laurent(expr) == 0


def test_the_file_holds_every_printed_entry():
    labels = [label for label, _ in printed_equations()]
    assert sum(lb.startswith("h(") for lb in labels) == 49 and len(set(lb for lb in labels if lb.startswith("h("))) == 49
    assert len(_printed("c_")) == 34 and len(_printed("g(")) == 7 and set(A_DEFINED) == {"A1", "A2", "A3"}
    # C: 49 places, c(5, 5) never printed, c(5, 6) printed twice, and a block printed twice.
    assert len(set(lb for lb in labels if lb.startswith("c("))) == 48 and "c(5, 5)" not in labels
    notation = {e.item for e in ERRATA if e.kind == "notation"}
    assert {label.replace("{", "").replace("}", "") for label in READINGS} <= notation  # each reading is an erratum


def test_the_a_shorthands_are_the_thesis_s():
    """A1, A2, A3 as Terms defines them (and the corrections use) are the printed ones."""
    t = SymbolicTerms(expand_a=True)
    assert [k for k, v in A_DEFINED.items() if sp.expand(v - getattr(t, k)) != 0] == []


def test_every_printed_h_entry_is_transcribed_exactly():
    t = SymbolicTerms()
    printed = _printed("h(")
    wrong = [f"h({i},{j})" for (i, j), f in sorted(printed_h.ENTRIES.items())
             if not _zero(f(t) - parse(printed[f"h({i}, {j})"]))]
    assert wrong == []


def test_every_printed_g_entry_is_transcribed_exactly():
    t = SymbolicTerms()
    printed = _printed("g(")
    parsed: dict[int, sp.Expr] = {}
    for i in range(7, 0, -1):  # printed g(7) first: each g(i) may name g(i + 1)
        parsed[i] = parse(printed[f"g({i})"]).subs({sp.Symbol(f"G_{k}"): v for k, v in parsed.items()})
    ours = printed_gc.gravity(t)
    assert [i for i in range(1, 8) if not _zero(ours[i - 1] - parsed[i])] == []


def test_every_printed_christoffel_symbol_is_transcribed_exactly():
    t = SymbolicTerms()
    printed = _printed("c_")
    ours = printed_gc.christoffel(t)
    assert set(ours) == {label[3:6] for label in printed}
    assert [k for k, v in sorted(ours.items()) if not _zero(v - parse(printed[f"c_{{{k}}}"]))] == []


def test_every_printed_coriolis_entry_is_transcribed_exactly():
    """c(i, j) as printed, in K_kji and qd; the first of the two entries labelled c(5, 6)
    is c(5, 5) (the errata's notation row); the repeated block repeats the same entries."""
    seen: dict[str, list[str]] = {}
    for label, rhs in printed_equations():
        if label.startswith("c("):
            seen.setdefault(label, []).append(rhs)
    first = {label: rhs[0] for label, rhs in seen.items()}
    first["c(5, 5)"] = seen["c(5, 6)"][0]
    first["c(5, 6)"] = seen["c(5, 6)"][1]
    for label, rhs in seen.items():
        if label != "c(5, 6)":
            assert len(set(rhs)) == 1, f"{label} is printed twice, differently"
    k = {name: sp.Symbol(f"K_{name}") for name in {*printed_gc.christoffel(SymbolicTerms()), "332", "324"}}
    entries = printed_gc.c_entries()
    wrong = [ij for ij, f in sorted(entries.items())
             if sp.expand(f(k, list(QD)) - parse(first[f"c({ij[0]}, {ij[1]})"], christoffel=True)) != 0]
    assert wrong == []


def _delta_family(item: str):
    t = SymbolicTerms()
    if item.startswith("h("):
        i, j = (int(v) for v in item[2:-1].split(","))
        return printed_h.ENTRIES[(i, j)](t) - corrected_h.ENTRIES[(i, j)](t)
    if item.startswith("g("):
        i = int(item[2:-1])
        return printed_gc.gravity(t)[i - 1] - corrected_gc.gravity(t)[i - 1]
    key = item[2:]
    return printed_gc.christoffel(t)[key] - corrected_gc.christoffel(t)[key]


VALUE_ERRATA = [e for e in ERRATA if e.kind == "value" and not e.item.startswith("C(")]


@pytest.mark.parametrize("erratum", VALUE_ERRATA, ids=[e.item for e in VALUE_ERRATA])
def test_each_erratum_states_exactly_what_the_print_gets_wrong(erratum):
    """printed - corrected is the erratum's delta, exactly: a transcription that drifts,
    or an erratum that says less (or more) than the print gets wrong, fails here."""
    assert erratum.delta, f"{erratum.item}: no delta (printed minus true, in the thesis's notation)"
    stated = parse(erratum.delta)
    assert _zero(_delta_family(erratum.item) - stated), (erratum.item, sp.expand(_delta_family(erratum.item)))


def test_the_corrected_entries_equal_the_definition_exactly():
    """Corrected H, g and Christoffel symbols against H from (2.62), g from (2.52) and
    (2.58), derived independently in tests/derivation.py (the A's expanded as printed)."""
    t = SymbolicTerms(expand_a=True)
    H, g, K = dv.mass_matrix(), dv.gravity(), dv.christoffel()
    assert [(i, j) for i in range(1, 8) for j in range(1, 8)
            if not _zero(H[i - 1, j - 1] - corrected_h.ENTRIES[(i, j)](t))] == []
    cg = corrected_gc.gravity(t)
    assert [i for i in range(1, 8) if not _zero(g[i - 1] - cg[i - 1])] == []
    ck = corrected_gc.christoffel(t)
    assert [k for k, v in sorted(ck.items()) if not _zero(K[tuple(int(d) for d in k)] - v)] == []
