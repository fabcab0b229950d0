"""The hand-written C that kernels paste, read from the files of emit/csrc/ (shipped as package data).

Each file is pasted as it is, byte for byte: `vector_base.h` into every kernel,
`<registry>/<name>.h` into a kernel that calls `<name>`: `scalar/` holds
emit/printer.py's `HELPERS`, `vector/` emit/vector.py's `VECTOR_HELPERS` (those
not printed from a pattern), `streams/` emit/streams.py's `HELPERS`.
A file may hold placeholders `@name@` for what differs between a double and a float
kernel (emit/reals.py fills them in; for double the text is the C pasted before there
were float kernels).  An edit to one therefore changes the generated C; the front end's fingerprint
(emit/abi.py) hashes these files with the Python sources, so kernels/ is then
stale until `python build.py` regenerates it.
"""

from __future__ import annotations

from pathlib import Path

CSRC = Path(__file__).with_name("csrc")


def c_text(name: str) -> str:
    """The text of `emit/csrc/<name>`."""
    return (CSRC / name).read_text(encoding="utf-8")
