"""The front end for a user's SymPy expressions: checked (`front.inspect`) and lowered to the IR
(`front.lower`).  What `compile()` returns lives in `symcompile/function/`."""

from symcompile.expressions.front import CompileError

__all__ = ["CompileError"]
