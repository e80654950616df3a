"""Refresh the README's results block from a benchmark's results.json (no hand-copied figures).

The block between ``<!-- results:begin -->`` and ``<!-- results:end -->`` in README.md is generated
from the committed results file (default docs/results/latest.json) by
:func:`nailkit.routing.results.results_markdown`. ``--from OUT/results.json`` first copies a new
benchmark's results there; ``--check`` only tells whether the block is up to date (exit 1 if not).

    python analysis/readme_results.py --from bench/results.json   # after `nailkit bench --out bench`
    python analysis/readme_results.py --check
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from nailkit.errors import NailkitError
from nailkit.files import atomic_write
from nailkit.routing.results import read_results, readme_block, replace_block, results_markdown

ROOT = Path(__file__).resolve().parents[1]
RESULTS = Path("docs/results/latest.json")
"""The committed results file, relative to the repository root (the README's links are relative to it)."""


def refresh(readme: Path, results: Path, source: str, new: Path | None = None, check: bool = False) -> bool:
    """Regenerate the block of ``readme`` from ``results`` (copied from ``new`` first, if given); True if it changed
    (with ``check``: nothing is written)."""
    if new is not None:
        data = new.read_bytes()
        read_results(new)  # refuse a file that is not a results file before it replaces the committed one
        if not check:
            results.parent.mkdir(parents=True, exist_ok=True)
            atomic_write(results, data)
    text = readme.read_text(encoding="utf-8")
    block = results_markdown(read_results(new if new is not None else results), source)
    changed = readme_block(text, str(readme)) != block
    if changed and not check:
        atomic_write(readme, replace_block(text, block, str(readme)))
    return changed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--from", dest="new", type=Path, metavar="RESULTS.json",
                        help=f"a benchmark's results.json to copy to {RESULTS} first")
    parser.add_argument("--readme", type=Path, default=ROOT / "README.md",
                        help="README to refresh (default: the repo's)")
    parser.add_argument("--results", type=Path, default=None,
                        help=f"the committed results file (default: {RESULTS} next to the README)")
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 if the block is out of date")
    args = parser.parse_args(argv)
    results = args.results if args.results is not None else args.readme.parent / RESULTS
    source = Path(results).resolve().relative_to(args.readme.parent.resolve()).as_posix() \
        if Path(results).resolve().is_relative_to(args.readme.parent.resolve()) else str(results)
    try:
        changed = refresh(args.readme, results, source, args.new, args.check)
    except (NailkitError, OSError) as exc:
        print(f"readme_results: {exc}", file=sys.stderr)
        return 2
    if args.check:
        print(f"{args.readme}: results block {'OUT OF DATE' if changed else 'up to date'} ({source})")
        return 1 if changed else 0
    print(f"{args.readme}: results block {'refreshed' if changed else 'already up to date'} from {source}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
