"""`compile()`'s callables: the compiled function (`compiled.py`), its call arguments
(`arguments.py`), the one-state call (`one_state.py`) and calls on dask arrays (`on_dask.py`)."""

from symcompile.function.compiled import CompiledFunction, compile

__all__ = ["CompiledFunction", "compile"]
