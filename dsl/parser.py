"""Parse task text into the AST (lark, LALR, with an indentation post-lexer)."""

from __future__ import annotations

import dataclasses
import functools
import math
import re
from pathlib import Path
from typing import ClassVar

from lark import Lark, Token, Transformer, UnexpectedCharacters, UnexpectedInput, UnexpectedToken, v_args
from lark.exceptions import UnexpectedEOF, VisitError
from lark.indenter import Indenter

from dsl import ast
from dsl.errors import Diagnostic, DSLError
from dsl.keywords import closest
from robots.textio import TextFileError, read_text


class _TaskIndenter(Indenter):
    NL_type = "_NL"
    OPEN_PAREN_types: ClassVar[list[str]] = ["LPAR", "LSQB"]
    CLOSE_PAREN_types: ClassVar[list[str]] = ["RPAR", "RSQB"]
    INDENT_type = "_INDENT"
    DEDENT_type = "_DEDENT"
    tab_len = 4


@functools.cache
def _parser() -> Lark:
    return Lark.open_from_package(
        "dsl", "task.lark", parser="lalr", postlex=_TaskIndenter(), propagate_positions=True, maybe_placeholders=True, cache=True
    )


# Labelled examples of common mistakes: the message of the closest one is shown.
_EXAMPLES = {
    "a statement must start with grab, place, move, home, open, close, retreat, move_both, handover, grab_both, place_both, "
    "let, for or include": [
        "pick left cube_1\n",
        'scene "a.yaml"\nfoo left\n',
        'scene "a.yaml"\nstart s\n\npick left c\n',
        "grab left a\npick left c\n",
    ],
    "'place' needs 'at' and a target: place ARM OBJECT at SLOT | (x, y, z[, yaw]) | on SUPPORT at (x, y)": [
        "place left cube_1 D1\n",
        "place left cube_1\n",
        'scene "a.yaml"\nstart s\n\ngrab left c\nplace left c D1\n',
    ],
    "a pose is (x, y, z) or (x, y, z, yaw), numbers with optional units": [
        "place left c at (0.5, 0.2)\n",
        "move left to (1, 2)\n",
        'scene "a.yaml"\nstart s\n\ngrab left c\nplace left c at (0.5, 0.2)\n',
        "handover a from left to right at (1, 2)\n",
    ],
    "move_both needs an indented block with one 'left:' and one 'right:' line": [
        "move_both:\n    left: grab a\n",
        "move_both:\n    grab left a\n    grab right b\n",
        "move_both:\nleft: grab a\n",
    ],
    "handover, grab_both and place_both are steps of their own (both arms act on one object), not a line of move_both": [
        "move_both:\n    left: handover a from left to right\n",
        "move_both:\n    right: grab_both a\n",
        "move_both:\n    left: place_both a at s\n",
        "grab left a\nmove_both:\n    left: handover a from left to right\n",
        'scene "a.yaml"\n\ngrab left a\nmove_both:\n    left: handover a from left to right\n',
        "grab left a\nmove_both:\n    right: grab_both a\n",
        "grab left a\nmove_both:\n    left: place_both a at s\n",
    ],
    "a hand-over reads: handover OBJECT from ARM to ARM [at (x, y, z)]": [
        "handover a\n",
        "handover a to right\n",
        "handover a from left\n",
        "handover a from left right\n",
        "handover left a to right\n",
        "grab left a\nhandover a to right\n",
        "grab left a\nhandover a from left\n",
        "grab left a\nhandover a from left right\n",
    ],
    "a block must be indented after a line ending in ':'": [
        "for c in [a]:\ngrab left c\n",
    ],
    "'within' needs a duration, e.g. 'within 2 s'": [
        "grab left a within\n",
    ],
    "unexpected indentation": [
        "grab left a\n    grab right b\n",
    ],
}


def _span(file: str, meta) -> ast.Span:
    if getattr(meta, "empty", True):
        return ast.Span(file, 1, 1, 1, 1)
    return ast.Span(file, meta.line, meta.column, meta.end_line, meta.end_column)


def _tok_span(file: str, tok: Token) -> ast.Span:
    return ast.Span(file, tok.line, tok.column, tok.end_line or tok.line, tok.end_column or tok.column + len(tok))


@v_args(meta=True)
class _ToAst(Transformer):
    """Builds the AST; does nothing else (checks live in dsl/semantics.py)."""

    def __init__(self, file: str) -> None:
        super().__init__()
        self.file = file

    def _s(self, meta) -> ast.Span:
        return _span(self.file, meta)

    # header ---------------------------------------------------------------------------
    def start(self, meta, children):
        header, *body = children
        return ast.Program(header, tuple(body), span=self._s(meta))

    def header(self, meta, children):
        fields: dict = {}
        for kind, value, span in children:
            if kind in fields:  # a header line given twice: the second would silently win
                first = fields[f"{kind}_span"]
                raise DSLError([Diagnostic(span, f"'{kind}' is given twice (first on line {first.line})", f"keep one '{kind}' line")])
            fields[kind] = value
            fields[f"{kind}_span"] = span
        return ast.Header(**fields, span=self._s(meta))

    def _string(self, tok) -> str:
        """A string literal's text; a control character in it (a NUL byte in a path) is refused here."""
        text = tok[1:-1]
        bad = next((ch for ch in text if ord(ch) < 32 or ord(ch) == 127), None)
        if bad is not None:
            raise DSLError([Diagnostic(_tok_span(self.file, tok), f"the string holds a control character (U+{ord(bad):04X}): "
                                       "paths and names are plain text")])  # fmt: skip
        return text

    def scene_decl(self, meta, c):
        return ("scene", self._string(c[0]), _tok_span(self.file, c[0]))

    def robot_decl(self, meta, c):
        return ("robot", str(c[0]), _tok_span(self.file, c[0]))

    def start_decl(self, meta, c):
        return ("start", str(c[0]), _tok_span(self.file, c[0]))

    # values ---------------------------------------------------------------------------
    def quantity(self, meta, c):
        num, unit = c
        try:
            value = float(num)
        except ValueError:  # pragma: no cover - the grammar only lets numbers through
            value = math.nan
        return ast.Quantity(value, str(unit) if unit is not None else None, str(num), span=self._s(meta))

    def pose(self, meta, c):
        x, y, z, yaw = ([*list(c), None])[:4]
        return ast.PoseLiteral(x, y, z, yaw, span=self._s(meta))

    def xy(self, meta, c):
        return ast.XY(c[0], c[1], span=self._s(meta))

    def arm(self, meta, c):
        return str(c[0])

    def within(self, meta, c):
        return c[0]

    def using(self, meta, c):
        return str(c[0])

    # expressions ----------------------------------------------------------------------
    def name(self, meta, c):
        return ast.Name(str(c[0]), span=self._s(meta))

    def list(self, meta, c):
        return ast.ListExpr(tuple(x for x in c if x is not None), span=self._s(meta))

    def zip(self, meta, c):
        return ast.Zip(tuple(c), span=self._s(meta))

    def objects_on(self, meta, c):
        support, of_type, nearest = (str(x) if x is not None else None for x in c)
        return ast.ObjectsOn(support, nearest, of_type, span=self._s(meta))

    def slots_matching(self, meta, c):
        return ast.SlotsMatching(self._string(c[0]), span=self._s(meta))

    def slice(self, meta, c):
        return ast.Slice(str(c[0]), int(c[1]) if c[1] is not None else None, int(c[2]) if c[2] is not None else None, span=self._s(meta))

    # operations -----------------------------------------------------------------------
    def grab(self, meta, c):
        return ast.Grab(c[0], c[1], c[2], span=self._s(meta))

    def place(self, meta, c):
        return ast.Place(c[0], c[1], c[2], c[3], span=self._s(meta))

    def place_on(self, meta, c):
        return ast.PlaceOn(c[0], c[1], str(c[2]), c[3], c[4], span=self._s(meta))

    def move(self, meta, c):
        arm, to, within = c
        return ast.Move(arm, str(to) if isinstance(to, Token) else to, within, span=self._s(meta))

    def home(self, meta, c):
        return ast.Home(c[0], c[1], span=self._s(meta))

    def hand(self, meta, c):
        return ast.Hand(str(c[0]), c[1], span=self._s(meta))

    def retreat(self, meta, c):
        return ast.Retreat(c[0], c[1], span=self._s(meta))

    def handover(self, meta, c):
        return ast.Handover(c[0], str(c[1]), str(c[2]), c[3], c[4], span=self._s(meta))

    def grab_both(self, meta, c):
        return ast.GrabBoth(c[0], c[1], span=self._s(meta))

    def place_both(self, meta, c):
        return ast.PlaceBoth(c[0], c[1], c[2], span=self._s(meta))

    def let_stmt(self, meta, c):
        return ast.Let(str(c[0]), c[1], span=self._s(meta))

    def include_stmt(self, meta, c):
        return ast.Include(self._string(c[0]), span=self._s(meta))

    def for_stmt(self, meta, c):
        names = tuple(str(x) for x in c if isinstance(x, Token) and x.type == "NAME")
        rest = [x for x in c if not (isinstance(x, Token) and x.type == "NAME")]
        iterable, *body = rest
        return ast.For(names, iterable, tuple(body), span=self._s(meta))

    def arm_op(self, meta, c):
        label, op = c
        return (str(label), op)

    def late_header(self, meta, c):
        kind, value, _ = c[0]
        return ast.LateHeader(kind, value, span=self._s(meta))

    def move_both(self, meta, c):
        using, within, a, b = c
        if b is None:  # one arm line: kept as written, reported by the checks
            return ast.MoveBoth(a[1], a[1], using, within, (a[0],), span=self._s(meta))
        ops = {}
        labels = (a[0], b[0])
        for label, op in (a, b):
            ops.setdefault(label, op)
        # both labels the same is reported by the semantic check (kept as written)
        left = ops.get("left", a[1])
        right = ops.get("right", b[1]) if labels != ("right", "right") else b[1]
        return ast.MoveBoth(left, right, using, within, labels, span=self._s(meta))


def parse(text: str, file: str = "<task>") -> ast.Program:
    """Parse task text. Raises DSLError with one labelled syntax diagnostic."""
    if not text.endswith("\n"):
        text += "\n"
    deep = _too_deep(text)
    if deep:
        raise DSLError(
            [
                Diagnostic(
                    ast.Span(file, deep, 1, deep, 2), f"blocks nested more than {MAX_NESTING} levels deep", source_line=_line(text, deep)
                )
            ]
        )
    try:
        tree = _parser().parse(text)
    except UnexpectedInput as exc:
        raise DSLError([_syntax_diagnostic(exc, text, file)]) from None
    except RecursionError:
        raise DSLError([Diagnostic(ast.Span(file, 1, 1, 1, 2), "blocks are nested too deeply to parse")]) from None
    except Exception as exc:  # the indenter raises plain errors on bad dedents
        line = _guess_line(text, exc)
        raise DSLError(
            [Diagnostic(ast.Span(file, line, 1, line, 2), f"syntax error: {_plain(exc)}", source_line=_line(text, line))]
        ) from None
    try:
        return _ToAst(file).transform(tree)
    except VisitError as exc:
        if isinstance(exc.orig_exc, DSLError):  # raised by the transformer itself (a doubled header line)
            d = exc.orig_exc.diagnostics[0]
            raise DSLError(
                [dataclasses.replace(d, span=dataclasses.replace(d.span, file=file), source_line=_line(text, d.span.line))]
            ) from None
        raise DSLError([Diagnostic(ast.Span(file, 1, 1, 1, 2), "blocks are nested too deeply to parse")]) from None
    except RecursionError:  # a guard behind _too_deep: the transformer recurses per level
        raise DSLError([Diagnostic(ast.Span(file, 1, 1, 1, 2), "blocks are nested too deeply to parse")]) from None


MAX_NESTING = 64  # block levels; the parser and lowering recurse once per level


def _too_deep(text: str) -> int:
    """The first line indented more than MAX_NESTING levels (tabs count 4), or 0."""
    limit = MAX_NESTING * _TaskIndenter.tab_len
    for n, line in enumerate(text.split("\n"), 1):
        stripped = line.lstrip(" \t")
        if stripped and not stripped.startswith("#") and len(line[: len(line) - len(stripped)].expandtabs(4)) > limit:
            return n
    return 0


def parse_file(path: str | Path) -> ast.Program:
    path = Path(path)
    try:
        text = read_text(path)
    except OSError as exc:
        raise DSLError([Diagnostic(ast.Span(str(path), 1, 1, 1, 1), f"cannot read task file: {exc.strerror or exc}")]) from None
    except TextFileError as exc:
        raise DSLError([Diagnostic(ast.Span(str(path), 1, 1, 1, 1), exc.detail)]) from None
    return parse(text, str(path))


def _line(text: str, line: int) -> str:
    lines = text.splitlines()
    return lines[line - 1] if 0 < line <= len(lines) else ""


def _plain(exc: Exception) -> str:
    msg = str(exc).strip().splitlines()
    return msg[0] if msg else type(exc).__name__


def _guess_line(text: str, exc: Exception) -> int:
    return max(1, len(text.splitlines()))


def _syntax_diagnostic(exc: UnexpectedInput, text: str, file: str) -> Diagnostic:
    line = getattr(exc, "line", None) or len(text.splitlines())
    col = getattr(exc, "column", None) or 1
    if line < 1:
        line, col = len(text.splitlines()) or 1, 1
    label = None
    word = isinstance(exc, UnexpectedCharacters) and ((exc.char.isascii() and exc.char.isalpha()) or exc.char == "_")
    if isinstance(exc, UnexpectedToken) or word:
        try:
            label = exc.match_examples(_parser().parse, _EXAMPLES, use_accepts=True)
        except Exception:  # match_examples re-parses; never let it mask the real error
            label = None
        if isinstance(exc, UnexpectedToken) and exc.token is not None and exc.token.type == "_INDENT":
            line, col = line + 1, 1  # the indenter reports the indent at the previous line end
    label = _two_hand_label(_line(text, line)) or label  # lark's examples cannot tell these states apart from place's
    if label is None:
        label = _describe(exc)
    width = 1
    if isinstance(exc, UnexpectedToken) and exc.token is not None and exc.token.type not in ("_NL", "$END", "_DEDENT", "_INDENT"):
        width = max(1, len(str(exc.token)))
    hint = _keyword_typo(_line(text, line), col) or _expected_hint(exc)
    return Diagnostic(ast.Span(file, line, col, line, col + width), f"syntax error: {label}", hint=hint, source_line=_line(text, line))


_TWO_HAND_LABELS = (
    (re.compile(r"^\s*(left|right)\s*:\s*(handover|grab_both|place_both)\b"),
     "handover, grab_both and place_both are steps of their own (both arms act on one object), not a line of move_both"),
    (re.compile(r"^\s*handover\b"), "a hand-over reads: handover OBJECT from ARM to ARM [at (x, y, z)]"),
    (re.compile(r"^\s*place_both\b"), "'place_both' needs 'at' and a target: place_both OBJECT at SLOT | (x, y, z[, yaw])"),
    (re.compile(r"^\s*grab_both\b"), "'grab_both' takes one object: grab_both OBJECT [within T]"),
)  # fmt: skip


def _two_hand_label(source: str) -> str | None:
    """The message for a broken hand-over, two-handed grab or carry line (None: not one)."""
    if re.search(r"\bat\s*\(", source):
        return None  # a pose's own message says more
    return next((label for pattern, label in _TWO_HAND_LABELS if pattern.search(source)), None)


def _keyword_typo(source: str, col: int) -> str:
    """'did you mean `grab`?' when the word at the error, or the one before it, is a misspelt keyword."""
    words = [(m.start() + 1, m.group()) for m in re.finditer(r"[A-Za-z_][A-Za-z0-9_]*", source)]
    at = [w for c, w in words if c <= col < c + len(w) or c == col]
    before = [w for c, w in words if c + len(w) < col]
    for word in at[-1:] + before[-1:]:
        close = closest(word)
        if close:
            return f"did you mean `{close}`?"
    return ""


def _describe(exc: UnexpectedInput) -> str:
    if isinstance(exc, UnexpectedCharacters):
        if not exc.char.isascii():
            return f"unexpected character {exc.char!r}: names are ASCII letters, digits and '_'"
        return f"unexpected character {exc.char!r}"
    if isinstance(exc, UnexpectedEOF):
        return "unexpected end of file"
    if isinstance(exc, UnexpectedToken):
        tok = exc.token
        if tok.type == "_NL":
            return "unexpected end of line"
        if tok.type == "$END":
            return "unexpected end of file"
        if tok.type in ("_INDENT", "_DEDENT"):
            return "unexpected indentation"
        return f"unexpected {str(tok)!r}"
    return "invalid syntax"


_NICE = {
    "NAME": "a name",
    "NUMBER": "a number",
    "STRING": 'a "string"',
    "ARM": "left or right",
    "UNIT": "a unit",
    "_NL": "end of line",
    "LPAR": "'('",
    "LSQB": "'['",
    "RPAR": "')'",
    "COMMA": "','",
    "COLON": "':'",
    "STRATEGY": "parallel, joint or sequential",
}


def _expected_hint(exc: UnexpectedInput) -> str:
    expected = getattr(exc, "expected", None) or getattr(exc, "allowed", None)
    if not expected:
        return ""
    names = sorted(
        {
            _NICE.get(e, f"'{e[4:].lower()}'" if e.startswith("_KW_") else e.lower().strip('"') if e.isupper() else e)
            for e in expected
            if not e.startswith("__") and e not in ("_INDENT", "_DEDENT")
        }
    )
    if not names or len(names) > 8:
        return ""
    return "expected " + ", ".join(names)
