"""The package's layers import only from layers before their own (docs/architecture.md)."""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "simba_cli"
ORDER = [
    {"__init__", "errors", "system"},
    {"problem"},
    {"logic", "belief", "geometry"},
    {"check"},
    {"planning"},
    {"io"},
    {"viz"},
    {"bench"},
    {"cli", "exits", "render", "arguments"},
]
LEVEL = {name: level for level, names in enumerate(ORDER) for name in names}


def _layer(module: str) -> str:
    return module.split(".")[1] if module.count(".") else "__init__"


def _imports(path: Path):
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("simba_cli"):
            yield node.lineno, node.module
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("simba_cli"):
                    yield node.lineno, alias.name


def test_every_module_belongs_to_a_layer():
    names = {
        p.stem if p.is_file() else p.name
        for p in PACKAGE.iterdir()
        if p.suffix == ".py" or (p.is_dir() and (p / "__init__.py").exists())
    }
    assert names <= set(LEVEL), f"modules without a layer: {sorted(names - set(LEVEL))}"


def test_no_module_imports_a_later_layer():
    bad = []
    for path in PACKAGE.rglob("*.py"):
        own = path.relative_to(PACKAGE).parts[0].removesuffix(".py")
        for line, module in _imports(path):
            other = _layer(module)
            if LEVEL[other] > LEVEL[own]:
                bad.append(f"{path.relative_to(PACKAGE.parent)}:{line} imports {module}")
    assert not bad, "\n".join(bad)
