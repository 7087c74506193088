"""Scene generators for fuzzing: grammar-aware scenes from the entity table, and byte-level
mutations of the corpus.

`scene(rng)` writes a valid or nearly valid MGF/MGFE scene: every entity and argument form
comes from `mgfe_lsp.entities.ENTITIES`, names are defined before use (mostly), fields follow
their context, and `xf`/`o` mostly balance. Then, with some probability, it is damaged the way
people and tools damage files: a word dropped or repeated, a huge or non-finite number, mixed
line endings, continuations, NUL bytes, invalid UTF-8, a huge array. `mutate(rng, data)` does
byte-level damage to any input (the corpus, or a generated scene).

Both take a `random.Random`, so a run is reproduced from its seed, and hypothesis can drive
them through `st.randoms()`.
"""

from __future__ import annotations

import random
from pathlib import Path

from mgfe_lsp.entities import ENTITIES, Arg

REPO = Path(__file__).resolve().parents[2]
CORPUS = sorted(p for p in (REPO / "corpus").rglob("*") if p.suffix in (".mgf", ".mgfe"))

ENUMS = {
    "PHF_TYPE": ("Isotropic", "Schlick", "Schlick2", "Henyey-Greenstein"),
    "TANGENT": ("TAN_FIXED", "TAN_LINEAR", "TAN_FLAT", "TAN_STEP", "TAN_SLOW", "TAN_FAST"),
    "PRE_INFINITY": ("PRE_CONSTANT", "PRE_LINEAR", "PRE_CYCLE", "PRE_CYCLE_RELATIVE",
                     "PRE_OSCILLATE"),
    "POST_INFINITY": ("POST_CONSTANT", "POST_LINEAR", "POST_CYCLE", "POST_CYCLE_RELATIVE"),
    "CHANNEL_TYPE": ("XTranslate", "YTranslate", "ZTranslate", "XRotate", "YRotate", "ZRotate"),
    "COORD": ("[X]", "[Y]", "[Z]"),
}  # fmt: skip
#: Where `ref:` kinds look names up (a `ref:point` is a cv or a pv).
SPACE_OF = {"point": ("cv", "pv"), "object": ("object",)}
PATHS = (
    "inc.mgf", "lamp.ies", "fog.grd", "tex.png", "sub/part.mgf", "missing.mgf",
    "../../../../etc/passwd", "/dev/zero", "pipe.mgf", "zero.mgf", "self.mgf", "sub",
)  # fmt: skip
NASTY_NUMBERS = ("1e300", "-1e300", "1e309", "1e-320", "0", "-0", "0.0", "1e16", "-1e-300",
                 "123456789012345678901234567890", ".5", "5.", "+1", "1e+308", "2e308")  # fmt: skip
BIG_INTS = ("1000000000000000000000", "100000000", "10000", "0", "-1", "2147483648")
JUNK = ("\x00", "\ud800", "\r", "\r\n", "\\\n", "\\\r\n", "\\\r", "\\ \n", "#", "{", "}",
        "é", "\u2028", "\x0c", "\t", "xf -a 100000000", "=", "-", "\ufeff")  # fmt: skip
KEYWORDS = sorted(k for k in ENTITIES if k not in ("#", "{", "}"))
TOP = [k for k in KEYWORDS if not ENTITIES[k].field_of]


def number(rng: random.Random, nasty: float = 0.03) -> str:
    if rng.random() < nasty:
        return rng.choice(NASTY_NUMBERS)
    r = rng.random()
    if r < 0.4:
        return str(rng.randint(-5, 5))
    if r < 0.8:
        return f"{rng.uniform(-10, 10):.{rng.randint(0, 6)}f}"
    if r < 0.9:
        return f"{rng.uniform(0, 1):.3g}"
    return f"{rng.uniform(-1, 1):.2e}"


class _Scene:
    def __init__(self, rng: random.Random, nasty: float) -> None:
        self.rng = rng
        self.nasty = nasty
        self.names: dict[str, list[str]] = {}
        self.lines: list[str] = []
        self.open: list[str] = []  # "xf" / "o" still to close

    def name(self, space: str) -> str:
        pool = self.names.setdefault(space, [])
        fresh = self.rng.random() < 0.8 or not pool
        n = f"{space[:2]}{len(pool)}" if fresh else self.rng.choice(pool)
        if n not in pool:
            pool.append(n)
        return n

    def ref(self, space: str) -> str:
        spaces = SPACE_OF.get(space, (space,))
        pool = [n for s in spaces for n in self.names.get(s, [])]
        if pool and self.rng.random() > self.nasty:
            return self.rng.choice(pool)
        return self.rng.choice(("zz", "a", "undefined", "v0", "_x"))

    def xform(self) -> list[str]:
        rng = self.rng
        out: list[str] = []
        arrays = 0
        for _ in range(rng.randint(1, 4)):
            flag = rng.choice(("-t", "-rx", "-ry", "-rz", "-s", "-mx", "-my", "-mz", "-a", "-i"))
            out.append(flag)
            if flag == "-t":
                out += [number(rng, self.nasty) for _ in range(3)]
            elif flag in ("-rx", "-ry", "-rz", "-s"):
                out.append(number(rng, self.nasty))
            elif flag in ("-a", "-i"):
                arrays += flag == "-a"
                if rng.random() < self.nasty:
                    out.append(rng.choice(BIG_INTS))
                else:
                    out.append(str(rng.randint(1, 3 if arrays > 1 else 6)))
        return out

    def arg(self, a: Arg, kw: str) -> list[str]:
        rng, k = self.rng, a.kind
        if k in ("number", "word"):
            return [number(rng, self.nasty)]
        if k == "int":
            return [rng.choice(BIG_INTS) if rng.random() < self.nasty else str(rng.randint(1, 4))]
        if k == "name":
            return [self.name("object" if kw == "o" else ENTITIES[kw].context or kw)]
        if k.startswith("ref:"):
            return [self.ref(k[4:])]
        if k == "path":
            return [rng.choice(PATHS)]
        if k == "=":
            return ["="]
        if k == "xform":
            return self.xform()
        if k == "hole":
            return ["-"]
        if k.startswith("enum:"):
            return [rng.choice(ENUMS[k[5:]])]
        if k == "pair":
            return [number(rng, self.nasty), self.ref("colour")]
        if k.startswith("option:"):
            _, flag, _ = k.split(":")
            return [flag, number(rng, self.nasty)]
        return [number(rng, self.nasty)]

    def entity(self, kw: str) -> list[str]:
        rng = self.rng
        ent = ENTITIES[kw]
        form = rng.choice(ent.forms)
        words = [kw]
        for a in form:
            if a.repeat == "1":
                n = 1
            elif a.repeat == "?":
                n = rng.randint(0, 1)
            elif a.repeat == "+":
                n = rng.randint(1, 5)
            else:
                n = rng.randint(0, 4)
            for _ in range(n):
                words += self.arg(a, kw)
        return words

    def fields_for(self, context_kw: str) -> list[str]:
        return [k for k in KEYWORDS if context_kw in ENTITIES[k].field_of]

    def build(self, size: int) -> str:
        rng = self.rng
        for _ in range(size):
            r = rng.random()
            if r < 0.08 and len(self.open) < 4:
                if rng.random() < 0.5:
                    self.lines.append(" ".join(["xf", *self.xform()]))
                    self.open.append("xf")
                else:
                    self.lines.append(f"o {self.name('object')}")
                    self.open.append("o")
                continue
            if r < 0.14 and self.open:
                kind = self.open.pop()
                self.lines.append(kind)
                continue
            if r < 0.18:
                self.lines.append(rng.choice(("# a comment", "#", "# mgfe: ignore[MG201]",
                                              "{ block\ncomment\n}", "")))  # fmt: skip
                continue
            kw = rng.choice(TOP)
            if kw == "v" and rng.random() < 0.6:  # most scenes are mostly vertices and faces
                vname = self.name("vertex")
                self.lines.append(f"v {vname} =")
                for field_kw in ("p", "n") if rng.random() < 0.3 else ("p",):
                    xyz = (number(rng, self.nasty) for _ in "xyz")
                    self.lines.append("\t" + " ".join([field_kw, *xyz]))
                continue
            words = self.entity(kw)
            self.lines.append(" ".join(words))
            ent = ENTITIES[kw]
            if ent.context and "=" in words:
                for fk in self.fields_for(kw):
                    if rng.random() < 0.5:
                        self.lines.append("\t" + " ".join(self.entity(fk)))
        while self.open and rng.random() > self.nasty:
            self.lines.append(self.open.pop())
        return "\n".join(self.lines) + "\n"


def scene(rng: random.Random, size: int | None = None, nasty: float = 0.05) -> str:
    """A generated scene; `nasty` is the rate of deliberately bad values and damage."""
    text = _Scene(rng, nasty).build(size if size is not None else rng.randint(1, 40))
    if rng.random() < nasty * 4:
        text = damage_text(rng, text)
    return text


def damage_text(rng: random.Random, text: str) -> str:
    """Word- and line-level damage that keeps most of the scene."""
    lines = text.split("\n")
    for _ in range(rng.randint(1, 3)):
        if not lines:
            break
        i = rng.randrange(len(lines))
        words = lines[i].split(" ")
        op = rng.randrange(7)
        if op == 0 and len(words) > 1:
            del words[rng.randrange(len(words))]
        elif op == 1:
            j = rng.randrange(len(words))
            words.insert(j, words[j])
        elif op == 2:
            words.insert(rng.randrange(len(words) + 1), rng.choice(JUNK))
        elif op == 3:
            words[rng.randrange(len(words))] = rng.choice(NASTY_NUMBERS)
        elif op == 4:
            lines.insert(i, lines[i])
        elif op == 5:
            lines[i] = lines[i] + rng.choice(("\r", "\\", " \\", "\\\r"))
        else:
            words = [w * rng.randint(2, 50) for w in words[:1]] + words[1:]
        lines[i] = " ".join(words)
    eol = rng.choice(("\n", "\n", "\n", "\r\n", "\r"))
    return eol.join(lines)


_CORPUS_DATA: list[bytes] = []


def corpus_bytes(rng: random.Random, limit: int | None = None) -> bytes:
    """A corpus file, or with `limit` a slice of one starting at a line (cheap executions)."""
    if not CORPUS:
        return b""
    if not _CORPUS_DATA:
        _CORPUS_DATA.extend(p.read_bytes() for p in CORPUS)
    data = rng.choice(_CORPUS_DATA)
    if limit is None or len(data) <= limit:
        return data
    start = data.rfind(b"\n", 0, rng.randrange(len(data) - limit)) + 1
    return data[start : start + limit]


def mutate(rng: random.Random, data: bytes) -> bytes:
    """Byte-level damage: flips, inserts, deletes, duplications, splices, special tokens."""
    buf = bytearray(data)
    for _ in range(rng.randint(1, 8)):
        op = rng.randrange(8)
        pos = rng.randint(0, len(buf))
        if op == 0 and buf:
            buf[min(pos, len(buf) - 1)] ^= 1 << rng.randrange(8)
        elif op == 1:
            buf[pos:pos] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 8)))
        elif op == 2 and buf:
            del buf[pos : pos + rng.randint(1, 32)]
        elif op == 3 and buf:
            a = rng.randrange(len(buf))
            chunk = buf[a : a + rng.randint(1, 64)]
            buf[pos:pos] = chunk * rng.randint(1, 4)
        elif op == 4:
            tok = rng.choice(JUNK).encode("utf-8", "surrogatepass")
            buf[pos:pos] = tok
        elif op == 5:
            buf[pos:pos] = rng.choice((b"\xff", b"\xc3", b"\xed\xa0\x80", b"\xef\xbb\xbf", b"\x80"))
        elif op == 6 and CORPUS:
            other = corpus_bytes(rng)
            a = rng.randint(0, len(other))
            buf[pos:pos] = other[a : a + rng.randint(1, 200)]
        else:
            buf[pos:pos] = rng.choice(NASTY_NUMBERS).encode() + b" "
    return bytes(buf)


def any_input(rng: random.Random, small: bool = False) -> bytes:
    """One fuzz input: a generated scene, a damaged one, or a mutated corpus file. `small`
    keeps inputs to a few hundred bytes (many more executions per second)."""
    size = rng.randint(1, 12) if small else None
    r = rng.random()
    if r < 0.55:
        return scene(rng, size).encode("utf-8", "surrogatepass")
    if r < 0.75:
        return mutate(rng, scene(rng, size).encode("utf-8", "surrogatepass"))
    return mutate(rng, corpus_bytes(rng, 600 if small else None))
