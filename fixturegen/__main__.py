"""``python -m fixturegen``: the same as the ``fixturegen`` script."""

from fixturegen.cli import main

if __name__ == "__main__":  # not when a worker process re-imports the main module
    raise SystemExit(main())
