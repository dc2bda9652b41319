"""The public functions of the motion core carry numpydoc sections (issue 9, Structure).

Every public function and method of ``buyofu`` (the ``buyofu`` command's module aside:
its functions are the command, documented by ``--help``) that takes parameters has a
``Parameters`` section naming each of them, and one whose annotation says it returns
something has a ``Returns`` (or ``Yields``) section.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

CORE = Path(__file__).resolve().parents[2] / "backend" / "buyofu"
EXEMPT_MODULES = {"cli.py"}


def _public_modules() -> list[Path]:
    out = []
    for path in sorted(CORE.rglob("*.py")):
        rel = path.relative_to(CORE)
        if rel.as_posix() in EXEMPT_MODULES:
            continue
        if any(part.startswith("_") and part != "__init__.py" for part in rel.parts):
            continue
        out.append(path)
    return out


def _public_functions(tree: ast.Module) -> list[tuple[str, ast.FunctionDef]]:
    found: list[tuple[str, ast.FunctionDef]] = []
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and not node.name.startswith("_"):
            found.append((node.name, node))
        elif isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
            for item in node.body:
                if isinstance(item, ast.FunctionDef) and not item.name.startswith("_"):
                    found.append((f"{node.name}.{item.name}", item))
    return found


def _parameters(fn: ast.FunctionDef) -> list[str]:
    args = fn.args
    names = [a.arg for a in [*args.posonlyargs, *args.args, *args.kwonlyargs]]
    if args.vararg:
        names.append(args.vararg.arg)
    if args.kwarg:
        names.append(args.kwarg.arg)
    return [n for n in names if n not in ("self", "cls")]


def _returns_something(fn: ast.FunctionDef) -> bool:
    r = fn.returns
    if r is None:
        return False
    if isinstance(r, ast.Constant) and r.value is None:
        return False
    return not (isinstance(r, ast.Name) and r.id in ("None", "NoReturn"))


def _section(doc: str, title: str) -> str | None:
    """The body of a numpydoc section, or None."""
    m = re.search(
        rf"^{title}\n-{{{len(title)}}}\n(.*?)(?=^\w[\w ]*\n-{{3,}}\n|\Z)", doc, re.M | re.S
    )
    return None if m is None else m.group(1)


def _problems(path: Path) -> list[str]:
    rel = path.relative_to(CORE).as_posix()
    out = []
    for name, fn in _public_functions(ast.parse(path.read_text(encoding="utf-8"))):
        if any(isinstance(d, ast.Name) and d.id == "overload" for d in fn.decorator_list):
            continue
        doc = ast.get_docstring(fn) or ""
        params = _parameters(fn)
        if params:
            section = _section(doc, "Parameters")
            if section is None:
                out.append(f"{rel}:{fn.lineno} {name}: no Parameters section")
            else:
                listed = set(re.findall(r"^\**(\w+)(?:\s*,\s*\**\w+)*\s*:", section, re.M))
                for line in re.findall(r"^(\**\w+(?:\s*,\s*\**\w+)+)\s*:", section, re.M):
                    listed |= {p.strip().lstrip("*") for p in line.split(",")}
                absent = [p for p in params if p not in listed]
                if absent:
                    out.append(f"{rel}:{fn.lineno} {name}: Parameters does not name {absent}")
        if _returns_something(fn) and _section(doc, "Returns") is None:
            if _section(doc, "Yields") is None:
                out.append(f"{rel}:{fn.lineno} {name}: no Returns section")
    return out


@pytest.mark.parametrize("path", _public_modules(), ids=lambda p: p.relative_to(CORE).as_posix())
def test_public_functions_have_numpydoc_sections(path: Path) -> None:
    problems = _problems(path)
    assert not problems, "\n".join(problems)


def test_the_check_finds_a_missing_section(tmp_path: Path) -> None:
    module = tmp_path / "m.py"
    module.write_text(
        'def f(x: int, y: int) -> int:\n    """Sum.\n\n    Parameters\n    ----------\n'
        '    x : int\n        One.\n    """\n    return x + y\n\n'
        'def g(a):\n    """No sections."""\n',
        encoding="utf-8",
    )
    tree = ast.parse(module.read_text(encoding="utf-8"))
    fns = dict(_public_functions(tree))
    doc_f = ast.get_docstring(fns["f"]) or ""
    assert _section(doc_f, "Parameters") is not None
    assert _section(doc_f, "Returns") is None
    assert _section(ast.get_docstring(fns["g"]) or "", "Parameters") is None
