"""Execute the example notebooks with nbclient.

    python examples/run_notebooks.py examples/*.ipynb          # run and keep the outputs in place
    python examples/run_notebooks.py --check examples/*.ipynb  # run in memory only (CI): fail on any error

Each notebook runs in a fresh kernel of this Python, from its own directory, with
a 10-minute limit per cell; a cell that raises fails the run (exit code 1).
"""

import argparse
import pathlib
import sys
import time

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("notebooks", nargs="+", type=pathlib.Path)
    parser.add_argument("--check", action="store_true", help="execute without writing the outputs back")
    args = parser.parse_args()
    failed = 0
    for path in args.notebooks:
        nb = nbformat.read(path, as_version=4)
        client = NotebookClient(
            nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent.resolve())}}
        )
        start = time.monotonic()
        try:
            client.execute()
        except CellExecutionError as e:
            failed += 1
            print(f"{path}: FAILED\n{e}", file=sys.stderr)
            continue
        print(f"{path}: ok ({time.monotonic() - start:.1f} s)")
        if not args.check:
            nbformat.write(nb, path)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
