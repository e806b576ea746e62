"""The code generator of the force elements' function (``crashlab.model.forces``, issue 13):
straight-line float arithmetic over the trees' coordinates, a constant 0 or 1 folded away, every
link frame and anchor point computed once, and the compiled code cached per source and per
template (the source up to its float constants: a study's geometries share one code).
"""

from __future__ import annotations

import collections
import hashlib
import linecache
import math
import re
import threading
import types
from collections.abc import Callable
from dataclasses import dataclass, field

import exudyn as exu

PRISMATIC_X, PRISMATIC_Y, REVOLUTE = 0, 1, 2


@dataclass(frozen=True)
class Anchor:
    """A point fixed to a link: tree ``tree`` (its name), link index, position in the link's
    joint frame [m]."""

    tree: str
    link: int
    local: tuple[float, float]


_Value = float | str  # a constant, or the name or expression of a float in the generated code
_Frame = dict[str, _Value]  # one link's frame in the generated code (see _Writer.link)


def _joint_code(joint: exu.JointType) -> int:
    if joint == exu.JointType.PrismaticX:
        return PRISMATIC_X
    if joint == exu.JointType.PrismaticY:
        return PRISMATIC_Y
    if joint == exu.JointType.RevoluteZ:
        return REVOLUTE
    raise ValueError(f"joint type {joint} is not planar")


def _text(v: _Value) -> str:
    """``v`` as Python source (a constant's repr reads back as the same float)."""
    if isinstance(v, float):
        return repr(float(v)) if math.isfinite(v) else f"float('{v}')"
    return v


def _add(a: _Value, b: _Value) -> _Value:
    if isinstance(a, float) and isinstance(b, float):
        return a + b
    if b == 0.0:  # exact: x + 0.0 is x
        return a
    if a == 0.0:
        return b
    return f"({_text(a)} + {_text(b)})"


def _sub(a: _Value, b: _Value) -> _Value:
    if isinstance(a, float) and isinstance(b, float):
        return a - b
    if b == 0.0:
        return a
    return f"({_text(a)} - {_text(b)})"


def _neg(a: _Value) -> _Value:
    return -a if isinstance(a, float) else f"(-{a})"


def _mul(a: _Value, b: _Value) -> _Value:
    if isinstance(a, float) and isinstance(b, float):
        return a * b
    # 0 x is 0 and 1 x is x for every finite x; a NaN state gives no force either way (the
    # elements skip it), so folding them changes no result
    if a == 0.0 or b == 0.0:
        return 0.0
    if a == 1.0:
        return b
    if b == 1.0:
        return a
    return f"{_text(a)} * {_text(b)}"


class _Writer:
    """Writes the Python source of one function over the trees' coordinates: the link frames
    and anchor points it needs, mirroring the connectors' formulas (see the module doc)."""

    def __init__(self, plan: dict[str, tuple], velocities: bool):
        self.plan = plan  # tree -> (tree number, base (x, y), per link (parent, joint, ...))
        self.velocities = velocities
        self.lines: list[str] = []
        self.depth = 1
        self._frames: dict[tuple[str, int], _Frame] = {}
        self._points: dict[Anchor, tuple[_Value, _Value, _Value, _Value]] = {}
        self.coordinates: set[int] = set()  # the coordinates the code reads
        self.forces: set[int] = set()  # the generalized forces it writes (g*)

    def line(self, text: str) -> None:
        self.lines.append("    " * self.depth + text)

    def let(self, name: str, value: _Value) -> _Value:
        """``value`` as a local variable ``name`` (a constant or a name stays itself)."""
        if isinstance(value, float) or value.isidentifier():
            return value
        self.line(f"{name} = {value}")
        return name

    def link(self, tree: str, i: int) -> _Frame:
        """Link ``i``'s joint frame: origin x, y, angle a, its cosine c and sine s, origin
        velocity vx, vy, angular velocity w, prismatic axis ax, ay [m, rad, m/s, rad/s]."""
        key = (tree, i)
        if key in self._frames:
            return self._frames[key]
        if self.depth != 1:  # a frame first written inside a branch is unset outside it
            raise AssertionError(f"link {i} of {tree} first needed inside a branch")
        number, (bx, by), links = self.plan[tree]
        parent, joint, jx, jy, rotation, k = links[i]
        if parent < 0:
            p: _Frame = {"x": bx, "y": by, "a": 0.0, "c": 1.0, "s": 0.0}
            p.update(vx=0.0, vy=0.0, w=0.0)
        else:
            p = self.link(tree, parent)
        name = f"{number}_{i}"
        self.coordinates.add(k)
        qi, qdi = f"q{k}", f"qd{k}"
        rx = self.let(f"rx{name}", _sub(_mul(p["c"], jx), _mul(p["s"], jy)))
        ry = self.let(f"ry{name}", _add(_mul(p["s"], jx), _mul(p["c"], jy)))
        x, y = _add(p["x"], rx), _add(p["y"], ry)
        a = _add(p["a"], rotation)
        f: _Frame = {}
        if joint == REVOLUTE:
            a = self.let(f"a{name}", _add(a, qi))
            c, s = self.let(f"c{name}", f"cos({a})"), self.let(f"s{name}", f"sin({a})")
        else:
            if rotation == 0.0:
                c, s = p["c"], p["s"]
            elif isinstance(a, float):
                c, s = math.cos(a), math.sin(a)
            else:
                a = self.let(f"a{name}", a)
                c, s = self.let(f"c{name}", f"cos({a})"), self.let(f"s{name}", f"sin({a})")
            axx, axy = (c, s) if joint == PRISMATIC_X else (_neg(s), c)
            f["ax"], f["ay"] = axx, axy
            x = _add(x, _mul(qi, axx))
            y = _add(y, _mul(qi, axy))
        f.update(x=self.let(f"x{name}", x), y=self.let(f"y{name}", y), a=a, c=c, s=s)
        if self.velocities:
            pw = p["w"]
            ux = _sub(p["vx"], _mul(pw, ry))
            uy = _add(p["vy"], _mul(pw, rx))
            if joint == REVOLUTE:
                w = _add(pw, qdi)
            else:
                # the slider's own motion, plus its frame's rotation carrying the offset
                ux = _add(ux, _sub(_mul(qdi, f["ax"]), _mul(_mul(pw, f["ay"]), qi)))
                uy = _add(uy, _add(_mul(qdi, f["ay"]), _mul(_mul(pw, f["ax"]), qi)))
                w = pw
            f["vx"], f["vy"] = self.let(f"vx{name}", ux), self.let(f"vy{name}", uy)
            f["w"] = self.let(f"w{name}", w)
        self._frames[key] = f
        return f

    def point(self, anchor: Anchor, name: str | None = None) -> tuple[_Value, ...]:
        """Position x, y of an anchor and its lever rx, ry from the link origin [m]; computed
        once (unless ``name`` is given: then anew, as locals ``name``x, ...)."""
        if name is None and anchor in self._points:
            return self._points[anchor]
        f = self.link(anchor.tree, anchor.link)
        lx, ly = (float(v) for v in anchor.local)
        tag = name if name is not None else f"p{len(self._points)}"
        rx = self.let(f"{tag}rx", _sub(_mul(f["c"], lx), _mul(f["s"], ly)))
        ry = self.let(f"{tag}ry", _add(_mul(f["s"], lx), _mul(f["c"], ly)))
        out = (self.let(f"{tag}x", _add(f["x"], rx)), self.let(f"{tag}y", _add(f["y"], ry)), rx, ry)
        if name is None:
            self._points[anchor] = out
        return out

    def velocity(self, anchor: Anchor, tag: str) -> tuple[_Value, _Value]:
        """The anchor's velocity [m/s] as locals ``tag``x, ``tag``y."""
        f = self.link(anchor.tree, anchor.link)
        _, _, rx, ry = self.point(anchor)
        w = f["w"]
        return (
            self.let(f"{tag}x", _sub(f["vx"], _mul(w, ry))),
            self.let(f"{tag}y", _add(f["vy"], _mul(w, rx))),
        )

    def apply(self, anchor: Anchor, point: tuple[_Value, ...], fx: str, fy: str, sign: str) -> None:
        """Generalized forces of the force ``sign`` (fx, fy) [N] at the anchor's ``point``:
        the point Jacobian's columns are the prismatic axes and ez x (p - joint origin)."""
        x, y = point[:2]
        tree = anchor.tree
        links = self.plan[tree][2]
        j = anchor.link
        while j >= 0:
            f = self.link(tree, j)
            k = links[j][5]
            if links[j][1] == REVOLUTE:
                term = _sub(_mul(fy, _sub(x, f["x"])), _mul(fx, _sub(y, f["y"])))
            else:
                term = _add(_mul(fx, f["ax"]), _mul(fy, f["ay"]))
            if term != 0.0:
                self.line(f"g{k} {sign}= {_text(term)}")
                self.forces.add(k)
            j = links[j][0]


CODE_CACHE_SIZE = 64  # compiled sources kept (a study's geometries beyond that recompile)
_CODE_CACHE: collections.OrderedDict[str, tuple[str, types.CodeType]] = collections.OrderedDict()


def _code(source: str, name: str) -> types.CodeType:
    """``source`` compiled (about 4 ms for a model's force function): a study's runs of one
    geometry share the code, since the laws and their parameters are not written in it.

    The source's lines are in ``linecache`` (tracebacks show them) as long as its code is
    cached: an evicted code takes its lines along, so a long calibration over geometries keeps
    at most CODE_CACHE_SIZE of them (about 60 kB each)."""
    key = f"{name}\0{source}"
    hit = _CODE_CACHE.get(key)
    if hit is not None:
        _CODE_CACHE.move_to_end(key)
        return hit[1]
    digest = hashlib.sha1(source.encode()).hexdigest()[:12]
    filename = f"<crashlab.model.forces: {name} {digest}>"
    code = compile(source, filename, "exec")
    linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
    _CODE_CACHE[key] = (filename, code)
    while len(_CODE_CACHE) > CODE_CACHE_SIZE:
        _, (old_file, _) = _CODE_CACHE.popitem(last=False)
        linecache.cache.pop(old_file, None)
    return code


# A float constant as repr writes it (digits with a point or an exponent), not part of a name
# or of another number; a line's strings and comments are matched first, whole, and left as
# they are
_TOKENS = re.compile(
    r"""(?P<skip>'(?:[^'\\\n]|\\.)*'|"(?:[^"\\\n]|\\.)*"|\#[^\n]*)"""
    r"|(?<![\w.])(?P<float>\d+\.\d*(?:e[+-]?\d+)?|\d+e[+-]?\d+)(?![\w.])"
)
_NO_DIGITS = str.maketrans("", "", "0123456789")
CONSTANT = "_k"  # + line and constant index: a float constant read by name
TEMPLATE_CACHE_SIZE = 16  # sources remembered by their text without digits (~0.2 MB each)
TEMPLATE_VARIANTS = 4  # codes per such source, each with another set of constants by name


@dataclass
class _Template:
    """The first source of a text without digits: its lines, and the codes compiled from it
    with some float constants read by name, by the set of those (line, index in the line)."""

    lines: list[str]
    variants: collections.OrderedDict[frozenset[tuple[int, int]], tuple[str, types.CodeType]] = (
        field(default_factory=collections.OrderedDict)
    )


_TEMPLATES: collections.OrderedDict[tuple[str, str], _Template] = collections.OrderedDict()
_TEMPLATE_LOCK = threading.Lock()


def _split(line: str) -> tuple[list[str], list[str]]:
    """(the line's pieces around its float constants, the constants' text)."""
    parts, literals, last = [], [], 0
    for m in _TOKENS.finditer(line):
        if m.group("float") is not None:
            parts.append(line[last : m.start()])
            literals.append(m.group("float"))
            last = m.end()
    parts.append(line[last:])
    return parts, literals


def _named(line: str, i: int, names: set[int]) -> str:
    """``line`` (number ``i``) with its constants whose index is in ``names`` by name."""
    parts, literals = _split(line)
    pieces = [parts[0]]
    for j, text in enumerate(literals):
        pieces += [f"{CONSTANT}{i}_{j}" if j in names else text, parts[j + 1]]
    return "".join(pieces)


def _code_and_constants(source: str, name: str) -> tuple[types.CodeType, dict[str, float]]:
    """The code of ``source`` and the globals it needs besides: ``source`` compiled, or the
    code of an earlier source that differs from it in float constants only, with those
    constants read by name (``_k<line>_<index>``, bound to the doubles of this source's).

    The same operations on the same doubles: a name bound to ``float(text)`` is the double the
    compiler makes of the constant ``text`` (both parse it with ``PyOS_string_to_double``), and
    a sign, a sum or a product the compiler folds from constants is the same IEEE operation
    done at run time. It saves the compile (17-30 ms for a model's force function) in a study
    whose runs differ in geometry: their sources differ in a few constants only (the backset
    moves the headrest's points: 6 of 1,933 lines). Sources are matched by their text without
    digits, then compared line by line: a differing line must differ in float constants only
    (not in a name's or an integer's digits), else the source is compiled as it is. One thread
    at a time (a Dask worker may run several)."""
    with _TEMPLATE_LOCK:
        return _template_code(source, name)


def _template_code(source: str, name: str) -> tuple[types.CodeType, dict[str, float]]:
    """:func:`_code_and_constants`, its lock held."""
    if f"{name}\0{source}" in _CODE_CACHE or CONSTANT in source or '"""' in source:
        return _code(source, name), {}
    tkey = (name, source.translate(_NO_DIGITS))
    template = _TEMPLATES.get(tkey)
    if template is None:
        _TEMPLATES[tkey] = _Template(source.split("\n"))
        while len(_TEMPLATES) > TEMPLATE_CACHE_SIZE:
            _, old = _TEMPLATES.popitem(last=False)
            for old_file, _ in old.variants.values():
                linecache.cache.pop(old_file, None)
        return _code(source, name), {}
    _TEMPLATES.move_to_end(tkey)
    lines, first = source.split("\n"), template.lines
    differ: set[tuple[int, int]] = set()
    literals: dict[int, list[str]] = {}  # the constants of this source's differing lines
    for i, (now, was) in enumerate(zip(lines, first, strict=True)):
        if now != was:
            (parts, texts), (old_parts, old_texts) = _split(now), _split(was)
            if parts != old_parts:  # a name, an integer or a string differs, not a constant
                return _code(source, name), {}
            differ.update(
                (i, j) for j, (a, b) in enumerate(zip(texts, old_texts, strict=True)) if a != b
            )
            literals[i] = texts
    found = next((n for n in template.variants if differ <= n), None)
    if found is None:
        found = frozenset(differ)
        named: dict[int, set[int]] = {}
        for i, j in found:
            named.setdefault(i, set()).add(j)
        text = "\n".join(_named(line, i, named[i]) if i in named else line
                         for i, line in enumerate(first))  # fmt: skip
        digest = hashlib.sha1(text.encode()).hexdigest()[:12]
        filename = f"<crashlab.model.forces: {name} {digest}, constants by name>"
        code = compile(text, filename, "exec")
        linecache.cache[filename] = (len(text), None, text.splitlines(True), filename)
        template.variants[found] = (filename, code)
        while len(template.variants) > TEMPLATE_VARIANTS:
            _, (old_file, _) = template.variants.popitem(last=False)
            linecache.cache.pop(old_file, None)
    template.variants.move_to_end(found)
    constants = {}
    for i, j in found:  # a constant of a line that is the first source's: that line's
        if i not in literals:
            literals[i] = _split(lines[i])[1]
        constants[f"{CONSTANT}{i}_{j}"] = float(literals[i][j])
    return template.variants[found][1], constants


def _compiled(source: str, name: str, namespace: dict) -> Callable:
    """The function ``name`` that ``source`` defines (its lines shown in tracebacks), with
    ``namespace`` (the elements' laws) as its globals."""
    code, constants = _code_and_constants(source, name)
    scope = {"sqrt": math.sqrt, "cos": math.cos, "sin": math.sin, "hypot": math.hypot}
    scope["inf"] = math.inf
    scope.update(namespace)
    scope.update(constants)
    exec(code, scope)
    return scope[name]


def _unpack(w: _Writer, size: int, velocities: bool) -> list[str]:
    """The function's first lines: its coordinates (Exudyn passes lists) as locals."""
    names = [f"q{k}" if k in w.coordinates else "_" for k in range(size)]
    lines = [f"    {', '.join(names)}, = q"]
    if velocities:
        lines.append(f"    {', '.join(n.replace('q', 'qd') for n in names)}, = q_t")
    return lines


@dataclass(frozen=True)
class BlockCode:
    """An outline element's ellipse against a convex block, for the generated force function
    (``crashlab.model.surface_contact.evaluate_block`` with its constants written in, issue
    24): semi-axes ``a``, ``b`` [m], the centre [m] and angle [rad] on the body's link, the
    block's vertices [m] and edge axes (normal x, z, projection low, high [m]) on the
    surface's link, the bounding circle's centre [m] and reach [m] (``evaluate_block``'s
    ``reach``), the square of the vertices' reach (``VERTEX_REACH``), the law
    (penetration [m], rate [m/s]) -> force [N] and a vertex's axis
    (``crashlab.model.surface_contact.vertex_axis``)."""

    a: float
    b: float
    centre: tuple[float, float]
    angle: float
    vertices: tuple[tuple[float, float], ...]
    axes: tuple[tuple[float, float, float, float], ...]
    reach: tuple[float, float, float]
    vertex_reach2: float
    law: Callable[[float, float], float]
    vertex_axis: Callable[..., tuple[float, float, float, float] | None]


def _atom(v: _Value) -> str:
    """``v`` as source that stays one operand whatever surrounds it."""
    text = _text(v)
    return text if text.isidentifier() or not text.startswith("-") else f"({text})"


def block_code(w: _Writer, n: int, block: BlockCode, body: _Frame, surface: _Frame) -> None:
    """``evaluate_block``'s operations, in its order, as straight-line code (the same floats:
    a constant is written as its repr; only the calls, tuples and loops go): on contact it sets
    D{n}, P{n}x, P{n}y, ux{n}, uy{n} and C{n} as the element's code reads them from the
    function's result. ``body``, ``surface``: the two links' frames (their cos and sin are
    the frames' own: the same doubles as cos and sin of their angles)."""
    o = f"o{n}"
    bx, bz, cb, sb = (_atom(body[k]) for k in ("x", "y", "c", "s"))
    sx, sz, cs, ss = (_atom(surface[k]) for k in ("x", "y", "c", "s"))
    ox, oz = (repr(float(v)) for v in block.centre)
    kx, kz, radius = (float(v) for v in block.reach)
    w.line(f"{o}cx = {bx} + {cb} * {ox} - {sb} * {oz}")
    w.line(f"{o}cz = {bz} + {sb} * {ox} + {cb} * {oz}")
    w.line(f"{o}dx = {o}cx - ({sx} + {cs} * {kx!r} - {ss} * {kz!r})")
    w.line(f"{o}dz = {o}cz - ({sz} + {ss} * {kx!r} + {cs} * {kz!r})")
    # apart when the bounding circles do not meet (a NaN state goes on, as there)
    w.line(f"if not ({o}dx * {o}dx + {o}dz * {o}dz > {radius * radius!r}):")
    w.depth += 1
    w.line("while True:  # one pass: break is evaluate_block's return None")
    w.depth += 1
    w.line(f"{o}th = {_atom(body['a'])} + {float(block.angle)!r}")
    w.line(f"{o}ct = cos({o}th)")
    w.line(f"{o}st = sin({o}th)")
    w.line(f"{o}bd, {o}bx, {o}bz, {o}bs = inf, 0.0, 0.0, 1.0")
    for nx0, nz0, low, high in block.axes:
        w.line(f"{o}ax = {cs} * {nx0!r} - {ss} * {nz0!r}")
        w.line(f"{o}az = {ss} * {nx0!r} + {cs} * {nz0!r}")
        w.line(f"{o}sh = {sx} * {o}ax + {sz} * {o}az")
        w.line(f"{o}lo = {float(low)!r} + {o}sh")
        w.line(f"{o}hi = {float(high)!r} + {o}sh")
        _overlap_code(w, o, block)
    for i, (x, z) in enumerate(block.vertices):
        w.line(f"{o}v{i}x = {sx} + {cs} * {float(x)!r} - {ss} * {float(z)!r}")
        w.line(f"{o}v{i}z = {sz} + {ss} * {float(x)!r} + {cs} * {float(z)!r}")
    for i in range(len(block.vertices)):
        _vertex_code(w, o, i, block)
    _block_force_code(w, n, block, body, surface)
    w.line("break")
    w.depth -= 2


def _overlap_code(w: _Writer, o: str, block: BlockCode, vertex: bool = False) -> None:
    """``_block_overlap``'s ``overlap`` of axis {o}ax, {o}az over {o}lo, {o}hi, then its
    early return (break) and its best axis so far."""
    a2, b2 = repr(block.a * block.a), repr(block.b * block.b)
    w.line(f"{o}nu = {o}ct * {o}ax + {o}st * {o}az")
    w.line(f"{o}nv = -{o}st * {o}ax + {o}ct * {o}az")
    w.line(f"{o}h = sqrt({a2} * {o}nu * {o}nu + {b2} * {o}nv * {o}nv)")
    w.line(f"{o}c = {o}cx * {o}ax + {o}cz * {o}az")
    w.line(f"{o}side = 1.0 if {o}c >= 0.5 * ({o}lo + {o}hi) else -1.0")
    w.line(f"{o}up = {o}c + {o}h")  # min(high, c + h) and max(low, c - h), as min and max
    w.line(f"{o}dn = {o}c - {o}h")  # pick: the first unless the second is beyond it
    w.line(f"{o}d = ({o}up if {o}up < {o}hi else {o}hi) - ({o}dn if {o}dn > {o}lo else {o}lo)")
    w.line(f"if {o}d <= 0.0:")
    w.line("    break")
    w.line(f"if {o}d < {o}bd:")
    w.line(f"    {o}bd, {o}bx, {o}bz, {o}bs = {o}d, {o}ax, {o}az, {o}side")


def _vertex_code(w: _Writer, o: str, i: int, block: BlockCode) -> None:
    """``_block_overlap``'s candidate axis of vertex ``i`` (the ellipse's normal at the
    vertex's nearest point) while the vertex is near the ellipse."""
    a, b = repr(float(block.a)), repr(float(block.b))
    w.line(f"{o}rx = {o}v{i}x - {o}cx")
    w.line(f"{o}rz = {o}v{i}z - {o}cz")
    w.line(f"{o}u = {o}ct * {o}rx + {o}st * {o}rz")
    w.line(f"{o}v = -{o}st * {o}rx + {o}ct * {o}rz")
    w.line(f"{o}r = ({o}u / {a}) ** 2 + ({o}v / {b}) ** 2")
    w.line(f"if not ({o}r >= {float(block.vertex_reach2)!r}):")
    w.depth += 1
    # the rarer part (a vertex near the ellipse: its nearest-point bisection) stays a call,
    # which keeps the code short to compile
    verts = ", ".join(f"({o}v{j}x, {o}v{j}z)" for j in range(len(block.vertices)))
    w.line(f"{o}va = vertex_axis({o}u, {o}v, {o}r, {a}, {b}, {o}ct, {o}st, ({verts},))")
    w.line(f"if {o}va is not None:")
    w.depth += 1
    w.line(f"{o}ax, {o}az, {o}lo, {o}hi = {o}va")
    _overlap_code(w, o, block)
    w.depth -= 2


def _block_force_code(w: _Writer, n: int, block: BlockCode, body: _Frame, surface: _Frame) -> None:
    """``evaluate_block`` after the overlap: the push, the contact point (the ellipse's
    support point), the penetration rate and the law's force."""
    o = f"o{n}"
    a2, b2 = repr(block.a * block.a), repr(block.b * block.b)
    bx, bz, bvx, bvz, bw = (_atom(body[k]) for k in ("x", "y", "vx", "vy", "w"))
    sx, sz, svx, svz, sw = (_atom(surface[k]) for k in ("x", "y", "vx", "vy", "w"))
    w.line(f"if not {o}bd < inf:  # no axis gave a number: a blown-up (NaN) state")
    w.line("    break")
    w.line(f"ux{n} = {o}bs * {o}bx")
    w.line(f"uy{n} = {o}bs * {o}bz")
    w.line(f"{o}nu = {o}ct * ux{n} + {o}st * uy{n}")
    w.line(f"{o}nv = -{o}st * ux{n} + {o}ct * uy{n}")
    w.line(f"{o}mu = {a2} * {o}nu")
    w.line(f"{o}mv = {b2} * {o}nv")
    w.line(f"{o}h = sqrt({o}nu * {o}mu + {o}nv * {o}mv)")
    w.line(f"P{n}x = {o}cx - ({o}ct * {o}mu - {o}st * {o}mv) / {o}h")
    w.line(f"P{n}y = {o}cz - ({o}st * {o}mu + {o}ct * {o}mv) / {o}h")
    w.line(f"{o}vsx = {svx} - {sw} * (P{n}y - {sz})")
    w.line(f"{o}vsz = {svz} + {sw} * (P{n}x - {sx})")
    w.line(f"{o}vbx = {bvx} - {bw} * (P{n}y - {bz})")
    w.line(f"{o}vbz = {bvz} + {bw} * (P{n}x - {bx})")
    w.line(f"{o}rate = ({o}vsx - {o}vbx) * ux{n} + ({o}vsz - {o}vbz) * uy{n}")
    w.line(f"D{n} = {o}bd")
    w.line(f"C{n} = law{n}(D{n}, {o}rate)")
