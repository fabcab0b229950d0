"""`symcompile …`: render, sweep, ledger, show, build, lab, serve and scene subcommands over the public API.

Every failure is one line on stderr, `symcompile: error: <parameter>: <rule>`,
and exit status 1 — argparse's usage errors included (its usage dump and exit
2 would break that promise of the README).  Outputs are checked before
anything is rendered: a typo in `-o` costs nothing.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence

from symcompile.cli.common import UsageError, cache_error
from symcompile.cli.parser import parser
from symcompile.jit.build import CompilerError

BROKEN_PIPE = 141  # 128 + SIGPIPE: the status of a process a closed pipe ends
__all__ = ["BROKEN_PIPE", "main", "parser"]


def main(argv: Sequence[str] | None = None) -> int:
    try:
        args = parser().parse_args(argv)
        status = args.run(args)
        sys.stdout.flush()  # a reader that went away is found here, not in the interpreter's exit
        return status
    except BrokenPipeError:
        # `symcompile show … | head`: the reader has what it wanted; stop quietly, and send what is
        # still buffered nowhere
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return BROKEN_PIPE
    except UsageError as err:
        message = str(err)
    except OSError as err:
        message = cache_error(err) or str(err)
    except (ValueError, CompilerError) as err:
        message = str(err)
    except MemoryError as err:
        message = f"out of memory: {err}"
    except KeyboardInterrupt:
        print("symcompile: interrupted", file=sys.stderr)
        return 130
    print(f"symcompile: error: {message}", file=sys.stderr)
    return 1


