"""Draw docs/layers.png, sphsim's layers, from the import-linter contract in pyproject.toml.

The layers come from the `layers` contract of `[tool.importlinter]` (top to bottom; `a | b` are
independent siblings), and each box's line of text from the first line of that subpackage's
docstring, so the picture cannot drift from what `lint-imports` enforces. The Sphinx build runs
this (docs/conf.py); by hand:

    python docs/layers_diagram.py [--pyproject pyproject.toml] [--output docs/layers.png]
"""
import argparse
import ast
import sys
import textwrap
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:          # Python 3.10
    import tomli as tomllib

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent

# Written into the PNG, so a test can read back which layers the committed picture shows.
LAYERS_KEY = "sphsim layers"


def read_contract(pyproject=ROOT / "pyproject.toml"):
    """(the layers contract's name, [[modules of one layer, siblings side by side], ...] top to
    bottom, [the names of the other contracts])."""
    with open(pyproject, "rb") as f:
        config = tomllib.load(f).get("tool", {}).get("importlinter")
    if not config:
        raise SystemExit(f"{pyproject}: no [tool.importlinter] section")
    root = config.get("root_package") or config.get("root_packages", [None])[0]
    layered = [c for c in config.get("contracts", []) if c.get("type") == "layers"]
    if not layered:
        raise SystemExit(f"{pyproject}: [tool.importlinter] has no contract of type 'layers'")
    contract = layered[0]
    containers = contract.get("containers") or [root]
    rows = []
    for layer in contract["layers"]:
        names = [name.strip().strip("()") for name in layer.replace(":", "|").split("|")]
        rows.append([name if not containers[0] or name.startswith(f"{containers[0]}.")
                     else f"{containers[0]}.{name}" for name in names if name])
    others = [c.get("name", c.get("type", "")) for c in config.get("contracts", []) if c is not contract]
    return contract.get("name", "layers"), rows, others


def summary(module, root=ROOT):
    """The first paragraph of `module`'s docstring, read from its source (nothing is imported)."""
    path = root.joinpath(*module.split("."))
    source = path / "__init__.py" if path.is_dir() else path.with_suffix(".py")
    if not source.is_file():
        return ""
    doc = ast.get_docstring(ast.parse(source.read_text())) or ""
    return " ".join(doc.split("\n\n")[0].split()).rstrip(".").replace("`", "")


def modules(package, root=ROOT):
    """The modules and subpackages of `package`, as its folder holds them."""
    path = root.joinpath(*package.split("."))
    if not path.is_dir():
        return []
    names = sorted(p.stem for p in path.glob("*.py") if not p.stem.startswith("__"))
    return names + sorted(f"{p.parent.name}/" for p in path.glob("*/__init__.py"))


def draw(rows, title, output, others=()):
    """One box per module, one row per layer, an arrow for the one direction imports may go."""
    from matplotlib.figure import Figure
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

    row_h, gap, width, left = 1.45, 0.35, 10.0, 1.2
    height = len(rows) * (row_h + gap) - gap
    foot = 0.45 * (len(others) + 1) if others else 0.0
    inches = 0.62 * (height + foot) + 1.1
    fig = Figure(figsize=(8.8, inches), dpi=110)
    ax = fig.add_axes((0.01, 0.01, 0.98, 1 - 0.9 / inches))
    ax.set_xlim(0, left + width + 0.1)
    ax.set_ylim(-0.1 - foot, height + 0.1)
    ax.axis("off")
    fig.text(0.5, 1 - 0.3 / inches, "sphsim's layers", fontsize=13, ha="center", va="center")
    fig.text(0.5, 1 - 0.6 / inches, f"import-linter contract: {title}", fontsize=9.5, ha="center",
             va="center", color="#444444")
    colours = ["#dbe9f6", "#e3f1e0", "#fbeed5", "#f3e0ef", "#e6e6f5", "#f6e3dc", "#dff2f2", "#eeeeee"]
    for i, row in enumerate(rows):
        y = height - (i + 1) * row_h - i * gap
        inner = 0.25
        box_w = (width - inner * (len(row) - 1)) / len(row)
        for j, module in enumerate(row):
            x = left + j * (box_w + inner)
            ax.add_patch(FancyBboxPatch((x, y), box_w, row_h, boxstyle="round,pad=0,rounding_size=0.12",
                                        facecolor=colours[i % len(colours)], edgecolor="#555555", lw=1))
            ax.text(x + 0.15, y + row_h - 0.28, module, fontsize=10.5, weight="bold", va="center",
                    family="monospace")
            chars = max(20, int(box_w * 10.5))
            ax.text(x + 0.15, y + row_h - 0.5, "\n".join(textwrap.wrap(summary(module), chars)[:2]),
                    fontsize=8.2, va="top", color="#333333")
            ax.text(x + 0.15, y + 0.1, "\n".join(textwrap.wrap("  ".join(modules(module)), chars)[-1:]),
                    fontsize=7.6, va="bottom", family="monospace", color="#1f4e79")
        if len(row) > 1:
            ax.text(left + width / 2, y - gap / 2, "(siblings: independent of each other)",
                    fontsize=7.5, ha="center", va="center", style="italic", color="#555555")
    ax.add_patch(FancyArrowPatch((left / 2, height - 0.2), (left / 2, 0.2), arrowstyle="-|>",
                                 mutation_scale=18, lw=1.6, color="#444444"))
    ax.text(left / 2 - 0.18, height / 2, "imports go downwards only", rotation=90, ha="center",
            va="center", fontsize=9, color="#444444")
    if others:
        ax.text(left, -0.35, "Also checked by lint-imports:", fontsize=9, weight="bold", va="center")
        for k, name in enumerate(others):
            ax.text(left + 0.2, -0.35 - 0.45 * (k + 1), f"- {name}", fontsize=8.5, va="center")
    layers = " ; ".join(" | ".join(row) for row in rows)
    data = _png(fig, layers)
    output = Path(output)
    if not output.is_file() or output.read_bytes() != data:
        output.write_bytes(data)
    return output


def _png(fig, layers):
    import io

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", metadata={"Software": None, LAYERS_KEY: layers})
    return buffer.getvalue()


def layers_in_png(path):
    """The layers a PNG drawn here shows, as written into it: 'a ; b | c ; ...' (top to bottom)."""
    from PIL import Image

    with Image.open(path) as image:
        return image.text.get(LAYERS_KEY)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pyproject", default=str(ROOT / "pyproject.toml"))
    parser.add_argument("--output", default=str(DOCS / "layers.png"))
    args = parser.parse_args(argv)
    title, rows, others = read_contract(Path(args.pyproject))
    print(draw(rows, title, args.output, others))


if __name__ == "__main__":
    main(sys.argv[1:])
