"""`python -m symcompile.cli …`, the same as the `symcompile` command."""

from symcompile.cli import main

raise SystemExit(main())
