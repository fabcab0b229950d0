"""The front end for a user's SymPy expressions: `compile` and what it returns."""

from symcompile.expressions.front import CompileError
from symcompile.expressions.function import Census, CompiledFunction, compile

__all__ = ["compile", "CompiledFunction", "CompileError", "Census"]
