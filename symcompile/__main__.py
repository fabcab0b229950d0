"""`python -m symcompile …`: the `symcompile` command (the lab runs its commands this way)."""

from symcompile.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
