"""Docs that stay true: check README.md and docs/**/*.md against the code and the generated files.

    python -m dempipe.tools.docs_check [REPO_ROOT]

prints one line per stale item, ``page:line: what (why)``, and exits 1 when there is any
(tests/test_docs.py runs it, so CI does). What it checks, each a convention of the docs
(docs/contributing.md says the same for writers):

(a) Numbers written by a command live in its generated file (``benchmarks/*.md``) and reach a page
    only by an include, ``--8<-- "benchmarks/NAME.md"`` (pymdownx.snippets). A table row in a page
    that repeats a generated file's row (the same label and a number of it, or two or more of its
    numbers) is a hand-typed copy and is reported, stale or not; so is a number in a sentence that
    names a generated file ("... in `benchmarks/measurement.md`: 64 s" drifts the day the file is
    rewritten). Numbers inside code spans (commands, field values) are not quotes.
(b) ``dempipe CMD [SUB] --option`` in a code span or a code block: the command, the subcommand and
    every ``--option`` must exist in the typer app (dempipe/cli.py, via typer.main.get_command); a
    bare ``--option`` span must be an option of some command.
(c) A scenario or material field in a code span (``cutter.wob``, ``rock.min_diameter``,
    ``study.settle_*``, ``--set bond.model=...``): its first part is a section of a scene's schema
    (dempipe/scenes/*, dempipe/scenario.py, dempipe/components/*) or of the material file's, and the
    whole dotted path must exist in it.
(d) A link to a file (README.md's links into docs/, which mkdocs does not see) and a
    repository path in a code span (``dempipe/analysis/steady.py``, ``templates/_cutter.j2``,
    ``tests/scenes/``) or a snippet include must exist; a bare template name (``_cutter.j2``) must be
    in templates/, a bare ``NAME.py`` somewhere in the repository. A dotted name under ``dempipe``
    (``dempipe.io.dump.read_dump``) must be a module file and a name it defines at its top level
    (read with ast, not imported).
(e) A generated file whose header names the rocks its runs stood on (the line
    ``Rocks as run (each rock's micro-parameter digest): `medium` `d9632322ef54` in 30 runs; ...``,
    dempipe.study.rocks_line) is stale where a built-in rock (dempipe/materials/NAME.toml) is named
    with a digest that is not its shipped file's (dempipe.components.material.micro_digest): the
    rock was recalibrated after those runs, so its numbers must be measured again. A file without
    the line (written before 2026-12-24) is not checked.
"""

from __future__ import annotations

import fnmatch
import re
import shlex
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Iterator, Optional

# files that commands write (each names its command, date and machine): quoted only by include
GENERATED_GLOBS = ("benchmarks/*.md",)
# first path segments that are the repository's own folders and files
REPO_ROOTS = ("dempipe", "templates", "tests", "benchmarks", "docs", ".ci", "README.md",
              "pyproject.toml", "mkdocs.yml")
# a code span whose last dotted part is one of these is a file name, not a field
FILE_EXTENSIONS = {"json", "md", "csv", "png", "toml", "txt", "html", "lammps", "j2", "py", "bin",
                   "lammpstrj", "restart", "so", "gz", "cpp", "h", "data", "yml", "lock", "log", "out"}
# bare file names checked against the repository (run outputs such as metrics.json are not)
BARE_REPO_EXTENSIONS = (".py", ".j2")

PLACEHOLDERS = {"key", "field", "name", "value"}
OPTION_PLACEHOLDERS = {"--option", "--options"}
SNIPPET = re.compile(r'^\s*-{1,}8<-{1,}\s+"([^"]+)"')
LINK = re.compile(r"\]\(([^)\s]+)\)")
CODE_SPAN = re.compile(r"(`+)(.+?)\1")
NUMBER = re.compile(r"(?<![\w.])[-+]?\d+(?:[.,]\d+)*(?:e[-+]?\d+)?(?![\w])", re.I)
GENERATED_REF = re.compile(r"benchmarks/[\w.\-]+\.md|RESULTS\.md")
FIELD = re.compile(r"^[a-z_][a-z0-9_]*(?:\.[a-z_*][a-z0-9_*]*)+$")
ROCK_DIGESTS = re.compile(r"`([A-Za-z0-9][\w.-]*)` ((?:`[0-9a-f]{12}` in \d+ runs?(?:, )?)+)")
DIGEST_RUNS = re.compile(r"`([0-9a-f]{12})` in (\d+) runs?")


@dataclass(frozen=True)
class Problem:
    page: str
    line: int
    item: str
    why: str

    def __str__(self) -> str:
        return f"{self.page}:{self.line}: {self.item} ({self.why})"


# ---- what the code says -------------------------------------------------------------------------

def _models_in(annotation) -> list:
    from pydantic import BaseModel

    out, todo = [], [annotation]
    while todo:
        a = todo.pop()
        if isinstance(a, type) and issubclass(a, BaseModel):
            out.append(a)
        todo.extend(getattr(a, "__args__", ()) or ())
    return out


def _paths(model, prefix: tuple = ()) -> Iterator[tuple[tuple, bool]]:
    """(dotted path, is a section) for every field of a pydantic model, recursively."""
    for name, info in model.model_fields.items():
        subs = _models_in(info.annotation)
        yield prefix + (name,), bool(subs)
        for sub in subs:
            yield from _paths(sub, prefix + (name,))


def schema_fields() -> tuple[set[str], set[str]]:
    """Every dotted field of every scene's scenario schema and of the material file; and the
    top-level sections (the first parts a field span may start with)."""
    from dempipe.components.material import Material
    from dempipe.scenes import SCENES

    fields, sections = set(), set()
    for model in [s.scenario_model for s in SCENES.values()] + [Material]:
        for path, is_section in _paths(model):
            fields.add(".".join(path))
            if is_section and len(path) == 1:
                sections.add(path[0])
    return fields, sections


def cli_tree():
    """The click command behind dempipe's typer app."""
    import typer.main

    from dempipe.cli import app

    return typer.main.get_command(app)


def _options(command) -> set[str]:
    names = {"--help"}
    for p in command.params:
        names.update(o for o in list(p.opts) + list(p.secondary_opts) if o.startswith("--"))
    return names


def _all_options(command) -> set[str]:
    names = _options(command)
    for sub in getattr(command, "commands", {}).values():
        names |= _all_options(sub)
    return names


# ---- reading pages ------------------------------------------------------------------------------

@dataclass
class Line:
    number: int
    text: str
    in_code: bool  # inside a fenced code block


def read_lines(path: Path) -> list[Line]:
    out, fence = [], None
    for i, text in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        stripped = text.lstrip()
        m = re.match(r"(`{3,}|~{3,})", stripped)
        if fence is None and m:
            fence = m.group(1)
            out.append(Line(i, text, True))
            continue
        if fence is not None:
            if stripped.startswith(fence[0] * len(fence)) and not stripped.strip(fence[0]).strip():
                fence = None
            out.append(Line(i, text, True))
            continue
        out.append(Line(i, text, False))
    return out


def _spans(text: str) -> list[str]:
    return [m.group(2).strip() for m in CODE_SPAN.finditer(text)]


def _without_spans(text: str) -> str:
    return CODE_SPAN.sub(" ", text)


def _cells(row: str) -> list[str]:
    return [c.strip() for c in row.strip().strip("|").split("|")]


def _numbers(text: str) -> list[str]:
    return [n.replace(",", "") for n in NUMBER.findall(_without_spans(text))]


def _is_table_row(text: str) -> bool:
    s = text.strip()
    return s.startswith("|") and s.count("|") >= 2 and not re.fullmatch(r"[|\s:\-]+", s)


# ---- the checks ---------------------------------------------------------------------------------

class Checker:
    def __init__(self, root: Path):
        self.root = root
        self.fields, self.sections = schema_fields()
        self.cli = cli_tree()
        self.every_option = _all_options(self.cli)
        self.generated_rows = self._generated_rows()

    def _generated_rows(self) -> list[tuple[str, int, list[str], list[str]]]:
        rows = []
        for pattern in GENERATED_GLOBS:
            for path in sorted(self.root.glob(pattern)):
                for line in read_lines(path):
                    if not line.in_code and _is_table_row(line.text):
                        cells = _cells(line.text)
                        nums = _numbers(line.text)
                        if nums:
                            rows.append((str(path.relative_to(self.root)), line.number, cells, nums))
        return rows

    def pages(self) -> list[Path]:
        pages = [self.root / "README.md"] if (self.root / "README.md").is_file() else []
        return pages + sorted((self.root / "docs").rglob("*.md"))

    def check(self) -> list[Problem]:
        problems = []
        for page in self.pages():
            problems += self.check_page(page)
        return problems + self.check_rocks()

    def shipped_digests(self) -> dict[str, str]:
        """Each built-in rock's micro-parameter digest, from the files under ROOT/dempipe/materials."""
        from ..components.material import load_material, micro_digest

        out = {}
        for path in sorted((self.root / "dempipe" / "materials").glob("*.toml")):
            material = load_material(str(path))
            out[material.name] = micro_digest(material)
        return out

    def check_rocks(self) -> list[Problem]:
        """(e): generated files that stand on a built-in rock's earlier micro-parameters."""
        from ..components.material import ROCKS_AS_RUN

        shipped, problems = None, []
        for pattern in GENERATED_GLOBS:
            for path in sorted(self.root.glob(pattern)):
                for line in read_lines(path):
                    if ROCKS_AS_RUN not in line.text:
                        continue
                    shipped = self.shipped_digests() if shipped is None else shipped
                    for rock in ROCK_DIGESTS.finditer(line.text.split(ROCKS_AS_RUN, 1)[1]):
                        name = rock.group(1)
                        for digest, n in DIGEST_RUNS.findall(rock.group(2)):
                            if name in shipped and digest != shipped[name]:
                                problems.append(Problem(
                                    str(path.relative_to(self.root)), line.number, f"`{name}` `{digest}`",
                                    f"stale: {n} of its runs stood on {name}'s micro-parameters {digest}, the "
                                    f"shipped file's are now {shipped[name]}: run the command of its first line again"))
        return problems

    def check_page(self, page: Path) -> list[Problem]:
        name = str(page.relative_to(self.root))
        problems: list[Problem] = []
        lines = read_lines(page)
        for line in lines:
            m = SNIPPET.match(line.text)
            if m:
                target = m.group(1).split(":")[0]
                if not (self.root / target).exists():
                    problems.append(Problem(name, line.number, f'--8<-- "{m.group(1)}"', "included file does not exist"))
                continue
            if line.in_code:
                cmd = re.sub(r"^\s*\$\s+", "", line.text).split("#")[0].strip()
                if cmd.startswith("dempipe "):
                    problems += [Problem(name, line.number, item, why) for item, why in self.check_command(cmd)]
                continue
            for span in _spans(line.text):
                problems += [Problem(name, line.number, item, why) for item, why in self.check_span(span)]
            for target in LINK.findall(_without_spans(line.text)):
                path = target.split("#")[0]
                if path and not re.match(r"[a-z]+:", path) and not (page.parent / path).exists():
                    problems.append(Problem(name, line.number, f"({target})", "the link's target does not exist"))
            if _is_table_row(line.text):
                problems += [Problem(name, line.number, item, why) for item, why in self.check_row(line.text)]
        problems += self.check_sentences(name, lines)
        return problems

    # (a) numbers
    def check_row(self, row: str) -> Iterable[tuple[str, str]]:
        cells, nums = _cells(row), _numbers(row)
        if not nums:
            return
        for source, number, gcells, gnums in self.generated_rows:
            same_label = len(cells[0]) > 2 and cells[0] == gcells[0] and not NUMBER.fullmatch(cells[0])
            shared = [n for n in nums if n in gnums]
            # two numbers in common are a copy only when they are not small counts (1, 2, 10)
            telling = {n for n in shared if re.search(r"[.e]", n, re.I) or len(n.lstrip("+-")) >= 3}
            if (same_label and shared) or len(telling) >= 2:
                yield (row.strip()[:80], f"a hand-typed copy of {source} line {number}: include the file "
                       f'with --8<-- "{source}" instead')
                return

    def check_sentences(self, name: str, lines: list[Line]) -> list[Problem]:
        """(a) in prose: a sentence (across the lines of its paragraph) that names a generated file
        quotes none of its numbers."""
        problems, paragraph = [], []
        for line in lines + [Line(0, "", False)]:
            prose = not (line.in_code or _is_table_row(line.text) or SNIPPET.match(line.text)
                         or line.text.lstrip().startswith("#"))
            if prose and line.text.strip():
                paragraph.append(line)
                continue
            text, starts = "", []
            for item in paragraph:
                starts.append((len(text), item.number))
                text += item.text.strip() + " "
            paragraph = []
            for m in re.finditer(r".+?(?:[.;](?=\s)|$)", text):
                sentence = m.group(0)
                if not GENERATED_REF.search(sentence):
                    continue
                nums = _numbers(GENERATED_REF.sub(" ", _without_spans(sentence)))
                if nums:
                    where = max(n for off, n in starts if off <= m.start())
                    problems.append(Problem(name, where, ", ".join(nums), "a number beside a generated file's "
                                            "name: quote the file by an include, not its numbers"))
        return problems

    # (b) - (d): code spans
    def check_span(self, span: str) -> Iterable[tuple[str, str]]:
        if span.startswith("--8<") or span in OPTION_PLACEHOLDERS:
            return
        if span.startswith("dempipe "):
            yield from self.check_command(span)
        elif span.startswith("--"):
            yield from self.check_options(span.split()[0], span)
        elif span.startswith("dempipe."):
            yield from self.check_module(span)
        elif self._pathlike(span):
            yield from self.check_path(span)
        else:
            key = span.split("=", 1)[0].strip()
            if FIELD.match(key):
                yield from self.check_field(key)

    def check_options(self, first: str, span: str) -> Iterable[tuple[str, str]]:
        opt = first.split("=")[0].strip("[]|,.;:")
        if opt.startswith("--") and opt not in self.every_option:
            yield f"`{opt}`", "no dempipe command has this option"
            return
        if opt == "--set":
            for tok in _tokens(span)[1:2]:
                yield from self.check_field(tok.split("=", 1)[0], strict=True)

    def check_command(self, text: str) -> Iterable[tuple[str, str]]:
        tokens = _tokens(text)
        command, path = self.cli, ["dempipe"]
        i = 1
        while getattr(command, "commands", None) is not None and i < len(tokens):
            word = tokens[i].strip("[]|")
            if word.startswith("-") or word.isupper() or word in ("...", ""):
                break
            sub = command.commands.get(word)
            if sub is None:
                yield f"`{' '.join(path + [word])}`", f"no such command (commands: {', '.join(sorted(command.commands))})"
                return
            command, path, i = sub, path + [word], i + 1
        known = _options(command)
        for j, tok in enumerate(tokens[i:], i):
            opt = tok.strip("[]|,;").split("=")[0]
            if not opt.startswith("--") or opt.endswith("...") or opt in OPTION_PLACEHOLDERS:
                continue
            if opt not in known:
                yield f"`{opt}`", f"not an option of `{' '.join(path)}`"
            elif opt in ("--set", "--vary"):
                value = tok.split("=", 1)[1] if "=" in tok.split("--")[-1] and not tok.startswith(opt + "=") else None
                value = tokens[j + 1] if value is None and j + 1 < len(tokens) else value
                if value and "=" in value and value.isascii():
                    yield from self.check_field(value.strip("[]").split("=", 1)[0], strict=True)

    def check_field(self, key: str, strict: bool = False) -> Iterable[tuple[str, str]]:
        parts = key.split(".")
        if not strict and (parts[0] not in self.sections or parts[-1] in FILE_EXTENSIONS):
            return
        if not FIELD.match(key) and not (strict and re.fullmatch(r"[a-z_]+", key)):
            return  # a placeholder such as KEY or FIELD
        if key in PLACEHOLDERS:
            return
        if any(fnmatch.fnmatchcase(f, key) for f in self.fields):
            return
        yield f"`{key}`", "no such scenario or material field"

    def _pathlike(self, span: str) -> bool:
        if " " in span or any(c in span for c in "<>*$~{}()") or span.startswith(("/", "http", "..", "./")):
            return False
        first = span.split("/")[0]
        if re.search(r"(?<![A-Za-z])[A-Z][A-Z_]+(?![A-Za-z])", span):
            return False  # a pattern: templates/_NAME.j2, RUN_DIR/figures
        if "/" in span:
            return first in REPO_ROOTS or first in ("components", "scenes", "io", "analysis", "plugin")
        return span.endswith(BARE_REPO_EXTENSIONS) or span in REPO_ROOTS

    def check_path(self, span: str) -> Iterable[tuple[str, str]]:
        rel = span.split(":")[0].rstrip("/")
        if "/" in rel:
            if (self.root / rel).exists() or (self.root / "dempipe" / rel).exists():
                return
            yield f"`{span}`", "no such file or folder in the repository"
            return
        if rel in REPO_ROOTS and (self.root / rel).exists():
            return
        if rel.endswith(".j2"):
            if not (self.root / "templates" / rel).is_file():
                yield f"`{span}`", "no such template in templates/"
            return
        for top in ("dempipe", "tests", "benchmarks", "templates"):
            if any((self.root / top).rglob(rel)):
                return
        yield f"`{span}`", "no file of this name in the repository"

    def check_module(self, span: str) -> Iterable[tuple[str, str]]:
        """`dempipe.a.b.name`: a module file under the repository (read, not imported: importing
        every module named would load matplotlib, MDAnalysis, ...) and a top-level name in it."""
        name = span.split("(")[0].split()[0].rstrip(".,;:")
        if not re.fullmatch(r"[A-Za-z_][\w.]*", name):
            return
        parts = name.split(".")
        k, source = len(parts), None
        while k > 0:
            source = self._module_file(parts[:k])
            if source is not None:
                break
            k -= 1
        if source is None:
            yield f"`{name}`", "no such module"
            return
        rest = parts[k:]
        if rest and rest[0] not in _top_level_names(source):
            yield f"`{name}`", f"{'.'.join(parts[:k])} has no {rest[0]!r}"

    def _module_file(self, parts: list[str]) -> Optional[Path]:
        base = self.root / ("templates" if parts[:2] == ["dempipe", "templates"] else "dempipe")
        rel = parts[2:] if parts[:2] == ["dempipe", "templates"] else parts[1:]
        for candidate in (base.joinpath(*rel, "__init__.py"), base.joinpath(*rel).with_suffix(".py") if rel else None):
            if candidate is not None and candidate.is_file():
                return candidate
        return None


def _top_level_names(path: Path) -> set[str]:
    """Names a module defines at its top level (functions, classes, assignments, imports), and
    its subpackages' and submodules' names."""
    import ast

    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            for target in (node.targets if isinstance(node, ast.Assign) else [node.target]):
                names.update(n.id for n in ast.walk(target) if isinstance(n, ast.Name))
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names.update((a.asname or a.name).split(".")[0] for a in node.names)
    if path.name == "__init__.py":
        names.update(p.stem for p in path.parent.iterdir() if p.suffix == ".py" or (p / "__init__.py").is_file())
    return names


def _tokens(text: str) -> list[str]:
    try:
        return shlex.split(text)
    except ValueError:
        return text.split()


def main(argv: Optional[list[str]] = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    root = Path(argv[0]) if argv else Path.cwd()
    problems = Checker(root.resolve()).check()
    for p in problems:
        print(p)
    if problems:
        print(f"docs check: {len(problems)} stale item(s)")
        return 1
    print("docs check: every number, command, field and path checked is current")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
