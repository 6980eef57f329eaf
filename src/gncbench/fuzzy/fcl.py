"""Read and write IEC 61131-7 Fuzzy Control Language (FCL) function blocks.

One module for one format: the reader and the writer share its keyword tables.

Supported (IEC 61131-7 part 7, with the common jFuzzyLogic/fuzzylite extensions marked *)::

    FUNCTION_BLOCK name
    VAR_INPUT  x : REAL; ...  END_VAR
    VAR_OUTPUT y : REAL; ...  END_VAR
    FUZZIFY x
        TERM t := (x1, mu1) (x2, mu2) ... ;     points, x non-decreasing
        TERM g := gauss mean sigma ;           * Gaussian
        RANGE := (lo .. hi) ;                  * input range (default: span of the points)
    END_FUZZIFY
    DEFUZZIFY y
        TERM ... ;
        METHOD : COG | COA | MM | LM | RM ;    COA = bisector of area (IEC); MM* = mean of max
        DEFAULT := value ;
        RANGE := (lo .. hi) ;
    END_DEFUZZIFY
    RULEBLOCK name
        AND : MIN | PROD | BDIF ;   OR : MAX | ASUM | BSUM ;  (each defaults to the other's dual)
        ACT : MIN | PROD ;          ACCU : MAX | BSUM | NSUM | SUM* ;
        RULE 1 : IF x IS [NOT] t AND (y IS u OR ...) THEN z IS v [, w IS s] [WITH 0.5] ;
    END_RULEBLOCK
    END_FUNCTION_BLOCK

Comments ``(* ... *)`` and ``// ...`` are skipped; keywords are case-insensitive.

Not supported, reported as errors with their position: singleton terms and ``COGS``,
``DEFAULT := NC`` (the engine is stateless), more than one ``RULEBLOCK`` or ``FUNCTION_BLOCK``,
hedges. Every error is an :class:`FCLError` (an :class:`InputError`) whose message starts with
``source:line:column``; a rule naming an unknown variable or term is such an error.

Hand-written: no maintained Python FCL reader supports NumPy 2 (pyfuzzylite 8 requires
NumPy < 2), and the writer must reproduce the engine's numbers exactly (floats are written with
``repr`` so that a write-read round trip is lossless).
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

from .._io import atomic_write, read_input_file
from ..errors import InputError
from .membership import Gaussian, MembershipFunction, PiecewiseLinear, Trapezoidal, Triangular
from .model import MAX_RULES, Antecedent, Clause, Connective, InputVariable, OutputVariable, Rule
from .system import FuzzySystem

__all__ = ["FCL_FILE_MAX_BYTES", "FCLError", "parse_fcl", "read_fcl", "to_fcl", "write_fcl"]

FCL_FILE_MAX_BYTES: int = 1 << 20
"""Largest FCL file read (1 MiB; a rule base of :data:`~gncbench.fuzzy.model.MAX_RULES` rules
takes well under 100 kB)."""

MAX_NESTING: int = 100
"""Deepest nesting of parentheses accepted in a rule condition (a deeper one is an FCLError,
not a RecursionError; real rule bases nest a few levels)."""

_METHODS = MappingProxyType({"COG": "centroid", "COA": "bisector", "MM": "mom", "MOM": "mom",
                             "LM": "lm", "RM": "rm"})
_METHOD_NAMES = MappingProxyType({"centroid": "COG", "bisector": "COA", "mom": "MM", "lm": "LM",
                                  "rm": "RM"})
_AND = MappingProxyType({"MIN": "min", "PROD": "prod", "BDIF": "bdif"})
_OR = MappingProxyType({"MAX": "max", "ASUM": "asum", "BSUM": "bsum"})
_DUAL_OR = MappingProxyType({"min": "max", "prod": "asum", "bdif": "bsum"})
_DUAL_AND = MappingProxyType({v: k for k, v in _DUAL_OR.items()})
_ACT = MappingProxyType({"MIN": "min", "PROD": "prod"})
_ACCU = MappingProxyType({"MAX": "max", "BSUM": "bsum", "NSUM": "nsum", "SUM": "sum"})


class FCLError(InputError):
    """An FCL syntax or semantic error at ``source:line:col``.

    Attributes
    ----------
    source : str
        File name (or ``"<string>"``).
    line, col : int
        1-based position of the offending token.
    message : str
        What is wrong.
    """

    def __init__(self, message: str, line: int, col: int, source: str = "<string>") -> None:
        self.source, self.line, self.col, self.message = source, line, col, message
        super().__init__(f"{source}:{line}:{col}", message, "valid IEC 61131-7 FCL")

    def __str__(self) -> str:
        return f"{self.source}:{self.line}:{self.col}: {self.message}"


@dataclass(frozen=True)
class _Tok:
    kind: str  # "id", "num", "op", "eof"
    text: str
    line: int
    col: int


_TOKEN = re.compile(
    r"(?P<ws>[ \t\r\n]+)|(?P<c1>\(\*.*?\*\))|(?P<c2>//[^\n]*)"
    r"|(?P<num>[+-]?(?:\d+(?:\.(?!\.)\d*)?|\.\d+)(?:[eE][+-]?\d+)?)"
    r"|(?P<id>[A-Za-z_][A-Za-z0-9_]*)|(?P<op>:=|\.\.|[:;(),])",
    re.DOTALL,
)


def _tokenize(text: str, source: str) -> list[_Tok]:
    toks: list[_Tok] = []
    pos, line, lstart = 0, 1, 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            raise FCLError(f"unexpected character {text[pos]!r}", line, pos - lstart + 1, source)
        kind = m.lastgroup or ""
        s = m.group()
        if kind in ("num", "id", "op"):
            toks.append(_Tok(kind, s, line, pos - lstart + 1))
        if kind == "c1" or kind == "ws" or kind == "c2":
            nl = s.count("\n")
            if nl:
                line += nl
                lstart = pos + s.rindex("\n") + 1
        pos = m.end()
    toks.append(_Tok("eof", "end of file", line, pos - lstart + 1))
    return toks


class _Parser:
    def __init__(self, text: str, source: str) -> None:
        self.source = source
        unterminated = _unterminated_comment(text)
        if unterminated:
            raise FCLError("unterminated comment '(*'", *unterminated, source)
        self.toks = _tokenize(text, source)
        self.i = 0
        self.depth = 0  # parentheses open in the current condition

    # -- token helpers
    def peek(self) -> _Tok:
        return self.toks[self.i]

    def err(self, msg: str, tok: _Tok | None = None) -> FCLError:
        t = tok or self.peek()
        return FCLError(msg, t.line, t.col, self.source)

    def next(self) -> _Tok:
        t = self.toks[self.i]
        if t.kind != "eof":
            self.i += 1
        return t

    def is_kw(self, *words: str) -> bool:
        t = self.peek()
        return t.kind == "id" and t.text.upper() in words

    def kw(self, *words: str) -> str:
        t = self.peek()
        if not self.is_kw(*words):
            raise self.err(f"expected {' or '.join(words)}, found {t.text!r}")
        self.next()
        return t.text.upper()

    def op(self, s: str) -> _Tok:
        t = self.peek()
        if t.kind != "op" or t.text != s:
            raise self.err(f"expected {s!r}, found {t.text!r}")
        return self.next()

    def ident(self, what: str) -> _Tok:
        t = self.peek()
        if t.kind != "id":
            raise self.err(f"expected {what}, found {t.text!r}")
        return self.next()

    def number(self, what: str = "a number") -> float:
        t = self.peek()
        if t.kind != "num":
            raise self.err(f"expected {what}, found {t.text!r}")
        self.next()
        v = float(t.text)
        if not math.isfinite(v):
            raise self.err(f"{what} must be finite", t)
        return v

    # -- grammar
    def parse(self) -> FuzzySystem:
        self.kw("FUNCTION_BLOCK")
        name = self.ident("the function block name").text
        inputs: dict[str, _Tok] = {}
        outputs: dict[str, _Tok] = {}
        fuzz: dict[str, tuple[_Tok, list, tuple[float, float] | None]] = {}
        defuzz: dict[str, dict] = {}
        block: dict | None = None
        while not self.is_kw("END_FUNCTION_BLOCK"):
            t = self.peek()
            if self.is_kw("VAR_INPUT", "VAR_OUTPUT"):
                target = inputs if self.kw("VAR_INPUT", "VAR_OUTPUT") == "VAR_INPUT" else outputs
                while not self.is_kw("END_VAR"):
                    v = self.ident("a variable name")
                    if v.text in inputs or v.text in outputs:
                        raise self.err(f"variable {v.text!r} declared twice", v)
                    self.op(":")
                    self.kw("REAL")
                    self.op(";")
                    target[v.text] = v
                self.kw("END_VAR")
            elif self.is_kw("FUZZIFY"):
                self.next()
                v = self.ident("an input variable name")
                if v.text not in inputs:
                    raise self.err(f"FUZZIFY of {v.text!r}, which is not a VAR_INPUT", v)
                if v.text in fuzz:
                    raise self.err(f"second FUZZIFY block for {v.text!r}", v)
                terms, rng, _, _ = self.var_body("END_FUZZIFY", output=False)
                fuzz[v.text] = (v, terms, rng)
            elif self.is_kw("DEFUZZIFY"):
                self.next()
                v = self.ident("an output variable name")
                if v.text not in outputs:
                    raise self.err(f"DEFUZZIFY of {v.text!r}, which is not a VAR_OUTPUT", v)
                if v.text in defuzz:
                    raise self.err(f"second DEFUZZIFY block for {v.text!r}", v)
                terms, rng, method, default = self.var_body("END_DEFUZZIFY", output=True)
                defuzz[v.text] = {"tok": v, "terms": terms, "range": rng, "method": method,
                                  "default": default}
            elif self.is_kw("RULEBLOCK"):
                if block is not None:
                    raise self.err("only one RULEBLOCK per function block is supported")
                self.next()
                self.ident("the rule block name")
                block = self.rule_block(inputs, outputs, fuzz, defuzz)
            elif t.kind == "eof":
                raise self.err("missing END_FUNCTION_BLOCK")
            else:
                raise self.err(f"expected VAR_INPUT, VAR_OUTPUT, FUZZIFY, DEFUZZIFY, RULEBLOCK "
                               f"or END_FUNCTION_BLOCK, found {t.text!r}")
        end = self.next()
        if self.peek().kind != "eof":
            raise self.err("text after END_FUNCTION_BLOCK (one function block per file)")
        for n, tok in inputs.items():
            if n not in fuzz:
                raise self.err(f"input {n!r} has no FUZZIFY block", tok)
        for n, tok in outputs.items():
            if n not in defuzz:
                raise self.err(f"output {n!r} has no DEFUZZIFY block", tok)
        if not inputs or not outputs:
            raise self.err("a function block needs a VAR_INPUT and a VAR_OUTPUT", end)
        if block is None:
            raise self.err("missing RULEBLOCK", end)
        ins = tuple(self.make_var(n, *fuzz[n]) for n in inputs)
        outs = tuple(self.make_out(n, defuzz[n]) for n in outputs)
        try:
            return FuzzySystem(ins, outs, tuple(block["rules"]), and_op=block["and"],
                               or_op=block["or"], activation=block["act"],
                               accumulation=block["accu"], name=name)
        except InputError as exc:  # pragma: no cover - semantic checks are done above
            raise self.err(str(exc), end) from None

    def make_var(self, name: str, tok: _Tok, terms: list, rng: tuple | None) -> InputVariable:
        lo, hi = self.resolve_range(name, tok, terms, rng)
        return InputVariable(name, lo, hi, tuple((t.text, mf) for t, mf in terms))

    def make_out(self, name: str, d: dict) -> OutputVariable:
        lo, hi = self.resolve_range(name, d["tok"], d["terms"], d["range"])
        return OutputVariable(name, lo, hi, tuple((t.text, mf) for t, mf in d["terms"]),
                              method=d["method"], default=d["default"])

    def resolve_range(self, name: str, tok: _Tok, terms: list,
                      rng: tuple | None) -> tuple[float, float]:
        if rng is not None:
            return rng
        xs = []
        for t, mf in terms:
            if mf.breakpoints is None:
                raise self.err(f"{name!r} has a Gaussian term {t.text!r}: give RANGE := "
                               "(lo .. hi)", t)
            xs += [p[0] for p in mf.breakpoints]
        if not xs or min(xs) >= max(xs):
            raise self.err(f"{name!r} needs RANGE := (lo .. hi) (its points span no interval)",
                           tok)
        return min(xs), max(xs)

    def var_body(self, end: str, output: bool) -> tuple[list, tuple | None, str, float | None]:
        terms: list[tuple[_Tok, MembershipFunction]] = []
        rng: tuple[float, float] | None = None
        method, default = "centroid", None
        names: set[str] = set()
        while not self.is_kw(end):
            t = self.peek()
            if self.is_kw("TERM"):
                self.next()
                tn = self.ident("a term name")
                if tn.text in names:
                    raise self.err(f"term {tn.text!r} defined twice", tn)
                names.add(tn.text)
                self.op(":=")
                terms.append((tn, self.term_shape(tn)))
                self.op(";")
            elif self.is_kw("RANGE"):
                self.next()
                self.op(":=")
                self.op("(")
                lo_tok = self.peek()
                lo = self.number("the lower end of RANGE")
                self.op("..")
                hi = self.number("the upper end of RANGE")
                self.op(")")
                self.op(";")
                if not lo < hi:
                    raise self.err("RANGE needs lo < hi", lo_tok)
                rng = (lo, hi)
            elif output and self.is_kw("METHOD"):
                self.next()
                self.op(":")
                mt = self.ident("a defuzzification method")
                if mt.text.upper() == "COGS":
                    raise self.err("COGS (singletons) is not supported; use COG", mt)
                if mt.text.upper() not in _METHODS:
                    raise self.err(f"unknown METHOD {mt.text!r}: allowed COG, COA, MM, LM, RM",
                                   mt)
                method = _METHODS[mt.text.upper()]
                self.op(";")
            elif output and self.is_kw("DEFAULT"):
                self.next()
                self.op(":=")
                if self.is_kw("NC"):
                    raise self.err("DEFAULT := NC is not supported (stateless engine); give a "
                                   "number")
                default = self.number("the DEFAULT value")
                self.op(";")
            elif t.kind == "eof":
                raise self.err(f"missing {end}")
            else:
                allowed = "TERM, RANGE, METHOD, DEFAULT" if output else "TERM, RANGE"
                raise self.err(f"expected {allowed} or {end}, found {t.text!r}")
        self.next()
        if not terms:
            raise self.err(f"no TERM before {end}")
        return terms, rng, method, default

    def term_shape(self, name_tok: _Tok) -> MembershipFunction:
        t = self.peek()
        try:
            if t.kind == "num":
                raise self.err("singleton terms are not supported; use points (x, mu)")
            if self.is_kw("GAUSS"):
                self.next()
                return Gaussian(self.number("the Gaussian mean"), self.number("sigma"))
            if self.is_kw("TRIAN"):
                self.next()
                return Triangular(self.number(), self.number(), self.number())
            if self.is_kw("TRAPE"):
                self.next()
                return Trapezoidal(self.number(), self.number(), self.number(), self.number())
            pts = []
            while self.peek().kind == "op" and self.peek().text == "(":
                self.next()
                x = self.number("the x of a point")
                self.op(",")
                mu = self.number("the membership of a point")
                self.op(")")
                pts.append((x, mu))
            if not pts:
                raise self.err(f"expected points (x, mu) for term {name_tok.text!r}, found "
                               f"{self.peek().text!r}")
            return PiecewiseLinear(tuple(pts))
        except FCLError:
            raise
        except InputError as exc:
            raise self.err(f"term {name_tok.text!r}: {exc}", t) from None

    def rule_block(self, inputs: dict, outputs: dict, fuzz: dict, defuzz: dict) -> dict:
        ops: dict[str, str] = {}
        rules: list[Rule] = []
        numbers: set[str] = set()
        while not self.is_kw("END_RULEBLOCK"):
            t = self.peek()
            if self.is_kw("AND", "OR", "ACT", "ACCU"):
                key = self.next().text.upper()
                if key in ops:
                    raise self.err(f"{key} given twice", t)
                self.op(":")
                table = {"AND": _AND, "OR": _OR, "ACT": _ACT, "ACCU": _ACCU}[key]
                v = self.ident(f"a value for {key}")
                if v.text.upper() not in table:
                    raise self.err(f"unknown {key} operator {v.text!r}: allowed "
                                   + ", ".join(table), v)
                ops[key] = table[v.text.upper()]
                self.op(";")
            elif self.is_kw("RULE"):
                self.next()
                num = self.next()
                if num.kind not in ("num", "id"):
                    raise self.err("expected a rule number", num)
                if num.text in numbers:
                    raise self.err(f"rule {num.text} defined twice", num)
                if len(rules) >= MAX_RULES:
                    raise self.err(f"more than {MAX_RULES} rules in the RULEBLOCK (the "
                                   "evaluation's memory grows with the square of the rule "
                                   "count)", num)
                numbers.add(num.text)
                self.op(":")
                rules.append(self.rule(inputs, outputs, fuzz, defuzz))
            elif t.kind == "eof":
                raise self.err("missing END_RULEBLOCK")
            else:
                raise self.err(f"expected AND, OR, ACT, ACCU, RULE or END_RULEBLOCK, found "
                               f"{t.text!r}")
        end = self.next()
        if not rules:
            raise self.err("RULEBLOCK without rules", end)
        and_op = ops.get("AND") or _DUAL_AND.get(ops.get("OR", "max"), "min")
        or_op = ops.get("OR") or _DUAL_OR[and_op]
        return {"and": and_op, "or": or_op, "act": ops.get("ACT", "min"),
                "accu": ops.get("ACCU", "max"), "rules": rules}

    def rule(self, inputs: dict, outputs: dict, fuzz: dict, defuzz: dict) -> Rule:
        self.kw("IF")
        ant = self.condition(inputs, fuzz)
        self.kw("THEN")
        cons = []
        while True:
            v = self.ident("an output variable")
            if v.text not in outputs:
                raise self.err(f"unknown output variable {v.text!r} (outputs: "
                               + ", ".join(outputs) + ")", v)
            if v.text not in defuzz:
                raise self.err(f"no DEFUZZIFY block for {v.text!r} before the RULEBLOCK "
                               "(it must come first)", v)
            self.kw("IS")
            tn = self.ident("a term")
            known = [tt.text for tt, _ in defuzz[v.text]["terms"]]
            if tn.text not in known:
                raise self.err(f"unknown term {tn.text!r} of {v.text!r} (terms: "
                               + ", ".join(known) + ")", tn)
            if any(c[0] == v.text for c in cons):
                raise self.err(f"{v.text!r} concluded twice in one rule", v)
            cons.append((v.text, tn.text))
            if self.peek().kind == "op" and self.peek().text == ",":
                self.next()
                continue
            break
        weight = 1.0
        if self.is_kw("WITH"):
            self.next()
            wt = self.peek()
            weight = self.number("the rule weight")
            if not 0.0 <= weight <= 1.0:
                raise self.err("rule weight must be in [0, 1]", wt)
        self.op(";")
        return Rule(ant, tuple(cons), weight)

    def condition(self, inputs: dict, fuzz: dict) -> Antecedent:
        items = [self.conjunction(inputs, fuzz)]
        while self.is_kw("OR"):
            self.next()
            items.append(self.conjunction(inputs, fuzz))
        return items[0] if len(items) == 1 else Connective("or", tuple(items))

    def conjunction(self, inputs: dict, fuzz: dict) -> Antecedent:
        items = [self.factor(inputs, fuzz)]
        while self.is_kw("AND"):
            self.next()
            items.append(self.factor(inputs, fuzz))
        return items[0] if len(items) == 1 else Connective("and", tuple(items))

    def factor(self, inputs: dict, fuzz: dict) -> Antecedent:
        t = self.peek()
        if t.kind == "op" and t.text == "(":
            if self.depth >= MAX_NESTING:
                raise self.err(f"parentheses nested deeper than {MAX_NESTING} levels")
            self.next()
            self.depth += 1
            c = self.condition(inputs, fuzz)
            self.depth -= 1
            self.op(")")
            return c
        v = self.ident("an input variable")
        if v.text not in inputs:
            raise self.err(f"unknown input variable {v.text!r} (inputs: "
                           + ", ".join(inputs) + ")", v)
        if v.text not in fuzz:
            raise self.err(f"no FUZZIFY block for {v.text!r} before the RULEBLOCK "
                           "(it must come first)", v)
        self.kw("IS")
        neg = False
        if self.is_kw("NOT"):
            self.next()
            neg = True
        tn = self.ident("a term")
        known = [tt.text for tt, _ in fuzz[v.text][1]]
        if tn.text not in known:
            raise self.err(f"unknown term {tn.text!r} of {v.text!r} (terms: "
                           + ", ".join(known) + ")", tn)
        return Clause(v.text, tn.text, neg)


def _unterminated_comment(text: str) -> tuple[int, int] | None:
    pos = 0
    while True:
        k = text.find("(*", pos)
        if k < 0:
            return None
        e = text.find("*)", k + 2)
        if e < 0:
            line = text.count("\n", 0, k) + 1
            col = k - (text.rfind("\n", 0, k) + 1) + 1
            return line, col
        pos = e + 2


def parse_fcl(text: str, source: str = "<string>", *, out_of_range: str = "clip") -> FuzzySystem:
    """Parse one FCL function block into a :class:`FuzzySystem`.

    Parameters
    ----------
    text : str
        The FCL source.
    source : str
        Name used in error messages (a file name).
    out_of_range : str
        Input policy of the returned system, ``"clip"`` or ``"error"`` (FCL has no field for
        it, so it is not part of the file).

    Returns
    -------
    FuzzySystem
        The system of the function block, with the input policy ``out_of_range``.

    Raises
    ------
    FCLError
        Syntax error, unknown variable or term, points out of order, unsupported feature; the
        message starts with ``source:line:col``.
    """
    fis = _Parser(text.removeprefix("\ufeff"), source).parse()
    if out_of_range == "clip":
        return fis
    return dataclasses.replace(fis, out_of_range=out_of_range)


def read_fcl(path: str | os.PathLike[str], *, out_of_range: str = "clip") -> FuzzySystem:
    """Read an FCL file (UTF-8); see :func:`parse_fcl`.

    Parameters
    ----------
    path : str or path-like
        The FCL file.
    out_of_range : str
        Input policy of the system, ``"clip"`` or ``"error"`` (see :class:`FuzzySystem`).

    Returns
    -------
    FuzzySystem
        The system of the file's function block.
    """
    p = Path(path)
    # a byte-order mark is accepted; FIFOs, devices, binary and oversized files are refused
    text = read_input_file(p, "FILE", FCL_FILE_MAX_BYTES, "a readable UTF-8 FCL file")
    return parse_fcl(text, str(p), out_of_range=out_of_range)


def _num(x: float) -> str:
    return repr(float(x))


def _term_text(mf: MembershipFunction) -> str:
    if isinstance(mf, Gaussian):
        return f"gauss {_num(mf.mean)} {_num(mf.sigma)}"
    return " ".join(f"({_num(x)}, {_num(m)})" for x, m in mf.breakpoints)


def _ant_text(ant: Antecedent, top: bool = True) -> str:
    if isinstance(ant, Clause):
        return f"{ant.variable} IS {'NOT ' if ant.negated else ''}{ant.term}"
    inner = f" {ant.op.upper()} ".join(_ant_text(a, False) for a in ant.items)
    return inner if top else f"({inner})"


def to_fcl(fis: FuzzySystem) -> str:
    """The FCL text of ``fis`` (lossless: floats written with ``repr``).

    Parameters
    ----------
    fis : FuzzySystem
        The system to write.

    Returns
    -------
    str
        The FCL function block, one statement a line, ending in a newline.

    Examples
    --------
    >>> from gncbench.fuzzy import InputVariable, OutputVariable, Rule, Triangular
    >>> e = InputVariable("e", -1, 1, (("N", Triangular(-2, -1, 1)), ("P", Triangular(-1, 1, 2))))
    >>> u = OutputVariable("u", 0, 1, (("L", Triangular(-1, 0, 1)), ("H", Triangular(0, 1, 2))))
    >>> fis = FuzzySystem((e,), (u,), (Rule.conjunction({"e": "N"}, {"u": "L"}),
    ...                                Rule.conjunction({"e": "P"}, {"u": "H"})))
    >>> parse_fcl(to_fcl(fis)).rules == fis.rules
    True
    """
    if not isinstance(fis, FuzzySystem):
        raise InputError("fis", fis, "a FuzzySystem")
    lines = [f"FUNCTION_BLOCK {fis.name}", "", "VAR_INPUT"]
    lines += [f"    {v.name} : REAL;" for v in fis.inputs]
    lines += ["END_VAR", "", "VAR_OUTPUT"]
    lines += [f"    {v.name} : REAL;" for v in fis.outputs]
    lines += ["END_VAR", ""]
    for v in fis.inputs:
        lines.append(f"FUZZIFY {v.name}")
        lines += [f"    TERM {t} := {_term_text(mf)};" for t, mf in v.terms]
        lines += [f"    RANGE := ({_num(v.lo)} .. {_num(v.hi)});", "END_FUZZIFY", ""]
    for v in fis.outputs:
        lines.append(f"DEFUZZIFY {v.name}")
        lines += [f"    TERM {t} := {_term_text(mf)};" for t, mf in v.terms]
        lines.append(f"    METHOD : {_METHOD_NAMES[v.method]};")
        if v.default is not None:
            lines.append(f"    DEFAULT := {_num(v.default)};")
        lines += [f"    RANGE := ({_num(v.lo)} .. {_num(v.hi)});", "END_DEFUZZIFY", ""]
    lines.append("RULEBLOCK rules")
    lines.append(f"    AND : {fis.and_op.upper()};")
    lines.append(f"    OR : {fis.or_op.upper()};")
    lines.append(f"    ACT : {fis.activation.upper()};")
    lines.append(f"    ACCU : {fis.accumulation.upper()};")
    for k, r in enumerate(fis.rules, start=1):
        then = ", ".join(f"{v} IS {t}" for v, t in r.consequents)
        w = "" if r.weight == 1.0 else f" WITH {_num(r.weight)}"
        lines.append(f"    RULE {k} : IF {_ant_text(r.antecedent)} THEN {then}{w};")
    lines += ["END_RULEBLOCK", "", "END_FUNCTION_BLOCK", ""]
    return "\n".join(lines)


def write_fcl(fis: FuzzySystem, path: str | os.PathLike[str]) -> Path:
    """Write ``fis`` as FCL to ``path`` atomically; return the path.

    Parameters
    ----------
    fis : FuzzySystem
        The system to write.
    path : str or path-like
        Destination file.

    Returns
    -------
    Path
        ``path``.
    """
    return atomic_write(path, to_fcl(fis))
