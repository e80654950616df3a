"""``nailkit check``: printability of any mesh (STL or 3MF). Exit 0 when every check passes, 1 otherwise."""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from nailkit.flags import default_text, positive
    from nailkit.geometry.printability import PrintLimits as S

    parser.add_argument("file", type=Path, help="mesh to check (.stl or .3mf, mm)")
    parser.add_argument("--nozzle", type=positive, metavar="MM", help=f"nozzle diameter, mm (default {S.nozzle_mm:g})")
    parser.add_argument(
        "--printer-volume", type=positive, nargs=3, metavar=("X", "Y", "Z"),
        help=f"build volume, mm (default {default_text(S.printer_volume_mm)})",
    )
    parser.add_argument("--json", action="store_true", help="print the report as JSON")


def run(args: argparse.Namespace) -> int:
    from nailkit.flags import apply
    from nailkit.geometry.printability import PrintLimits, check_mesh, load_mesh

    limits = apply(PrintLimits(), args, {"nozzle": "nozzle_mm", "printer_volume": "printer_volume_mm"})
    check_mesh_file(args.file)
    report = check_mesh(load_mesh(args.file), limits)
    if args.json:
        print(json.dumps({"file": str(args.file), **report.to_dict()}, indent=2))
    else:
        print("\n".join(report_lines(args.file, report)))
    return 0 if report.passed else 1


def check_mesh_file(path: Path) -> None:
    """Refuse what is not a mesh file, naming the problem (a folder, a FIFO, an unreadable or corrupt STL) before the
    mesh reader guesses."""
    from nailkit.errors import InputFileError
    from nailkit.input_files import check_input_file, read_input_bytes

    expected = "an .stl or .3mf file"
    check_input_file(path, expected)
    if path.suffix.lower() == ".stl":
        problem = stl_problem(read_input_bytes(path, expected))
        if problem:
            raise InputFileError(f"{path}: not a readable STL file: {problem}")


def stl_problem(data: bytes) -> str | None:
    """Why ``data`` is neither a binary STL (84-byte header, 50 bytes per triangle) nor an ASCII one; None if it is
    one."""
    count = int.from_bytes(data[80:84], "little") if len(data) >= 84 else None
    if count is not None and len(data) == 84 + 50 * count:
        return None  # binary, whatever its header says
    binary = (
        f"{len(data)} bytes is too short for a binary STL"
        if count is None
        else f"as binary, its header announces {count} triangles ({84 + 50 * count} bytes) but it has {len(data)} bytes"
    )
    if not data.lstrip().startswith(b"solid"):
        return f"{binary}, and it is not ASCII STL (which starts with 'solid')"
    try:
        text = data.decode("ascii")
    except UnicodeDecodeError as exc:
        return f"{binary}, and as ASCII STL byte {exc.start} is not text"
    if text.count("vertex") % 3 or "endsolid" not in text:
        return "ASCII STL cut short (no 'endsolid', or a facet without its three vertices)"
    return None


def report_lines(path: Path, report) -> list[str]:
    """Human lines of a printability report."""
    o = report.orientation
    lines = [f"{path}: {'printable' if report.passed else 'NOT printable as is'}"]
    for c in report.checks:
        value = f"{c.value:.3f}" if isinstance(c.value, float) else str(c.value)
        lines.append(f"  {'PASS' if c.passed else 'FAIL'}  {c.name:<12} {value:>12}   {c.limit}")
    lines.append(
        f"  recommended orientation: {o.down} axis down, {o.height_mm:.1f} mm tall, {o.overhang_area_mm2:.1f} mm^2 "
        "overhang"
    )
    if report.min_wall_at_mm is not None:
        x, y, z = report.min_wall_at_mm
        lines.append(f"  thinnest wall at ({x:.2f}, {y:.2f}, {z:.2f}) mm")
    return lines
