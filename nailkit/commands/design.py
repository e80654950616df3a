"""``nailkit design``: write the printable 2+1 nail set (STL/STEP/3MF), preview and manifest of a design."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from nailkit.errors import NailkitError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from nailkit.flags import names, out_path, positive
    from nailkit.geometry.export import ExportOptions

    parser.add_argument("design", nargs="?", help="design TOML file, or the name of a shipped design")
    parser.add_argument(
        "--out", type=out_path, help="output folder (with --all-shipped: default the repository's exports/)"
    )
    parser.add_argument(
        "--format",
        type=lambda text: names(text.lower()),
        help=f"comma-separated part formats (default {','.join(ExportOptions.formats)})",
    )
    parser.add_argument(
        "--stroke", type=positive, metavar="MM",
        help="stroke of the assembly preview, mm (default: smallest cable diameter)",
    )
    parser.add_argument("--json", action="store_true", help="print the manifest as JSON")
    parser.add_argument(
        "--all-shipped", action="store_true", help="regenerate every shipped design, one subfolder each"
    )


def run(args: argparse.Namespace) -> int:
    from nailkit.flags import apply
    from nailkit.geometry.export import ExportOptions, summary_lines

    if args.all_shipped == (args.design is not None):
        raise NailkitError("give either a DESIGN (TOML file or shipped name) or --all-shipped")
    options = apply(ExportOptions(), args, {"format": "formats", "stroke": "stroke_mm"})
    manifests = (
        _export_all_shipped(args.out, options) if args.all_shipped else _export_one(args.design, args.out, options)
    )
    if args.json:
        print(json.dumps(manifests if args.all_shipped else manifests[next(iter(manifests))], indent=2))
        return 0
    for folder, manifest in manifests.items():
        print("\n".join(summary_lines(manifest)))
        print(f"wrote {len(manifest['files']) + 1} files to {folder}")
    return 0


def _export_one(design_arg: str, out: Path | None, options) -> dict[str, dict]:
    from nailkit.geometry.design import design_path, load_design
    from nailkit.geometry.export import export_design

    if out is None:
        raise NailkitError("--out DIR is required")
    source = design_path(design_arg)
    design = load_design(source)
    return {str(out): export_design(design, out, options, design_toml=source)}


def default_exports_dir() -> Path:
    """The repository's ``exports/`` folder (source checkouts only)."""
    from nailkit.catalogue import shipped_dir

    root = shipped_dir("designs").parent
    if not (root / "pyproject.toml").is_file():
        raise NailkitError("--all-shipped outside a source checkout needs --out DIR")
    return root / "exports"


def _export_all_shipped(out: Path | None, options) -> dict[str, dict]:
    """Build every shipped design first (nothing is written if one fails), then write them all."""
    from nailkit.geometry.design import design_names, load_design, shipped_design_path
    from nailkit.geometry.export import build_nail_set, remove_export, write_nail_set

    out = default_exports_dir() if out is None else out
    names = design_names()
    sets = {}
    for name in names:
        source = shipped_design_path(name)
        sets[name] = build_nail_set(load_design(source), options, design_toml=source)
    manifests = {}
    for name, nail_set in sets.items():
        write_nail_set(out / name, nail_set)
        manifests[str(out / name)] = nail_set.manifest
    if out.is_dir():
        for folder in sorted(p for p in out.iterdir() if p.is_dir() and p.name not in names):
            remove_export(folder)
    return manifests
