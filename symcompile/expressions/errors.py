"""The front end's one error: what symcompile cannot compile, named with the rule."""


class CompileError(ValueError):
    """An expression or argument symcompile cannot compile; the message names it and the rule."""


class ImplementedCall(CompileError):
    """The front end met a call of an `implemented_function`: `compile()` stages the kernel around it
    (function/staged.py); raised on its own only where staging cannot help."""
