"""One report over several benchmark folders (e.g. the anchor-angle sweep, one ``nailkit bench --settings
anchor-N --out DIR`` per angle): their trial records together into one set of tables, results.json and report.

The folders must hold trials of one design, robot and noise model (the tables refuse a mix). Each
folder's ``bench.json`` is kept in results.json under ``produced_by.bench_settings`` by folder. The
report's example trials show their videos from the folders' ``media``.

    python analysis/combine_benchmarks.py bench-anchor-0 bench-anchor-30 bench-anchor-60 --out bench-sweep
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from nailkit.errors import InputFileError, NailkitError
from nailkit.routing.bench import read_trials
from nailkit.routing.report import MEDIA_FOLDER, write_report
from nailkit.routing.results import read_bench_settings, write_results
from nailkit.routing.tables import write_tables


def combine(folders: list[Path], out: Path) -> list[Path]:
    """Write the tables, results.json and report.html of every trial in ``folders`` into ``out``."""
    records, settings = [], {}
    for folder in folders:
        found = read_trials(folder)
        if not found:
            raise InputFileError(f"{folder}: no trial records in {folder / 'trials'}")
        records += found
        settings[str(folder)] = read_bench_settings(folder)
    written = write_tables(out, records)
    written.append(write_results(out, records, bench_settings={"folders": settings}))
    media = [folder / MEDIA_FOLDER for folder in folders if (folder / MEDIA_FOLDER).is_dir()]
    written.append(write_report(out, records, media_dir=media))
    return written


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="+", type=Path, help="benchmark output folders (nailkit bench --out)")
    parser.add_argument("--out", type=Path, required=True, help="folder for the combined tables and report")
    args = parser.parse_args(argv)
    if len(set(args.folders)) != len(args.folders) or args.out in args.folders:
        print("combine_benchmarks: folders must be distinct and --out not one of them", file=sys.stderr)
        return 2
    try:
        written = combine(args.folders, args.out)
    except NailkitError as exc:
        print(f"combine_benchmarks: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {', '.join(str(p) for p in written)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
