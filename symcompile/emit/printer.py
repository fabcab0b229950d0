"""The C99 printer of symcompile: sympy's `C99CodePrinter` with these overrides.

Overrides (everything else is sympy's stock printing):

- ``_print_Piecewise``: one compact nested ternary ``(c0 ? e0 : (c1 ? e1 : e2))``
  on one line, through a ``_select`` hook the vector printer overrides.
- ``_print_Pow``: integer exponents up to 8 become products (``(x*x*x)``,
  parenthesised so that they may stand in a denominator),
  exactly rounded like numpy's products, larger ones up to 1024 ``symc_powi`` (binary
  powering; sympy#8997's complaint was ``pow()`` for integer powers), beyond that ``pow``
  (binary powering's error grows with the exponent); -1 is ``1.0/x``, -2 … -8 are
  products of ``(1.0/x)`` (``1.0/(x*x)`` overflowed where x**-2 is a subnormal), and
  below, ``pow`` (``1.0/`` the power overflowed first); ``x**(1/2)`` (or ``x**0.5``) is ``sqrt``
  and ``x**(-1/2)`` ``1.0/sqrt(x)``;
  a symbolic exponent is ``symc_pow`` (an integer exponent in [1, 1024] by
  squaring, else ``pow``); any other exponent ``pow``.
- ``_print_Max`` / ``_print_Min``: ``symc_max`` / ``symc_min``, which propagate
  NaN like numpy's ``maximum``.  C's ``fmax(0, NaN)`` is 0 and would silently
  swallow the NaNs that the raw assembly (docs/scene.md §8) exists to show.
- ``_print_Integer`` / ``_print_Rational``: an integer beyond 2**53 is printed
  as a double literal (a C integer literal would overflow), a rational with a
  numerator or denominator beyond it as its correctly rounded double (``p.0/q.0``
  would round both first: inf/inf is NaN); ``HUGE_VAL`` beyond the double range.
- ``_print_BooleanTrue`` / ``_print_BooleanFalse``: ``1`` / ``0`` (no stdbool).
- ``_print_<function>`` for every function of the one table (symcompile/mathfunctions.py): its C form,
  ``name(args)`` — libm's (``sin``, ``tgamma``, ``fabs``, …), one of our helpers (``symc_sign``: NaN stays
  NaN, as numpy.sign; ``symc_heaviside(x, h0)``, as numpy.heaviside; ``symc_lgamma``, scipy's gammaln:
  -inf at -inf, where C's lgamma gives +inf, thread-safe; ``symc_sinsign``, the exact sign of a sine,
  symcompile/sinsign.py; ``symc_sinc``, ``symc_mod``, ``symc_logaddexp(2)``, numpy's), or
  ``symc_sp_<ufunc>``: a scipy.special ufunc's own loop on one element, through the pointers the kernel
  is given when it is loaded (``scipy_helpers``; jit/scipy_loops.py).
- ``_print_NumberSymbol``: a constant without a C macro (EulerGamma, …) as its
  double value.
- ``_print_Mul`` with a Rational coefficient whose denominator is no power of two: a
  division by it (``(x)/7.0``), numpy's ``x/7``, not a product with a rounded ``1/7``.
- ``_print_Add`` / ``_print_Mul`` of operands only (symbols and numbers, what
  `symcompile.compile`'s shallow assignments are made of): the operands joined
  in their order, without the stock printer's term sorting and coefficient
  analysis, which cost ~200 µs a statement (minutes for a million-op kernel);
  ``_print_Float`` is memoised for the same reason, and prints the correctly
  rounded double of the Float where sympy's 17 digits would round twice.  Anything else is printed
  by the stock methods.

A printer prints for one real type (`real`, emit/reals.py): a float32 kernel's numbers are literals of
their float32 values as numpy rounds them (``0.1f``: ``np.float32(0.1)``; ``_print_Float``,
``_print_Integer`` beyond 2**24, ``_print_Rational``, ``_print_Pi``, ``_print_Exp1``,
``_print_NumberSymbol``), ``1.0f`` in reciprocals, and libm's float functions (``sinf``, ``sqrtf``,
``powf``, ``fabsf``); its helpers are the same files typed for float (`helpers(real)`).

Every helper a printed kernel calls is C text in `HELPERS` (emit/csrc/scalar/); `helpers_for`
returns just those a kernel uses, so the generated files carry no dead code.
"""

from __future__ import annotations

import functools
import math
import re

import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.precedence import PRECEDENCE

from symcompile.emit import complex_calls
from symcompile.emit.ctext import c_text
from symcompile.emit.reals import F64, Real
from symcompile.mathfunctions import TABLE, TABLE_ENTRIES, Function

MAX_UNROLLED_POWER = 8
# binary powering beyond this exponent loses to pow(): its relative error grows with n (x**12345 8.6e-13,
# x**10**6 1.7e-11 against numpy's pow), so larger integer exponents are pow()'s, as symc_pow's are
MAX_POWI = 1024

# name → C text (emit/csrc/scalar/<name>.h, of the kernel's real type: emit/reals.py); emitted (in this order)
# when a kernel's text calls the name
_SCALAR_FILES = ("symc_max", "symc_min", "symc_powi", "symc_pow", "symc_sign", "symc_heaviside", "symc_lgamma",
                 "symc_sinsign", "symc_sinc", "symc_mod", "symc_logaddexp", "symc_logaddexp2")
HELPERS: dict[str, str] = {name: F64.typed(c_text(f"scalar/{name}.h")) for name in _SCALAR_FILES}

# scipy.special's functions: a ufunc loop's C types (numpy's float64, and int64: `long` on LP64 Linux)
_LOOP_TYPES = {"d": "double", "l": "int64_t"}
SCIPY_SETTER = "symc_scipy_set"
_TO_LONG = """static inline int64_t symc_sp_long(double x)
{
    /* numpy's cast of a float64 to int64 (scipy's spherical_jn takes np.asarray(n, dtype=long)): toward
       zero; NaN and values beyond the range are INT64_MIN, as x86-64's conversion gives */
    return x == x && fabs(x) < 9223372036854775808.0 ? (int64_t)x : INT64_MIN;
}
"""


def scipy_base(f: Function) -> str:
    """`symc_sp_<ufunc>`: the stem of a scipy function's C names (its loop's, its helpers')."""
    assert f.scipy is not None
    return f"symc_sp_{f.scipy[1].lstrip('_')}"


def scipy_name(f: Function, vector: bool = False) -> str:
    """The helper a kernel calls: `symc_sp_<ufunc>` (`_<output>` of a ufunc of several), `vsp_…` on blocks."""
    _, _, types, out = f.scipy
    stem = scipy_base(f) + ("" if len(types.split("->")[1]) == 1 else f"_{out}")
    return "vsp_" + stem[len("symc_sp_"):] if vector else stem


def scipy_loop(f: Function) -> str:
    return scipy_base(f) + "_loop"


def c_name(f: Function, real: Real = F64) -> str:
    """The scalar C function of a table entry: a scipy loop's helper, one of ours, or libm's of `real`'s type."""
    if f.scipy is not None:
        return scipy_name(f)
    return f.c if f.c.startswith("symc_") else real.libm(f.c)


def _scipy_call(f: Function, lanes: str, real: Real = F64) -> str:
    """The body of a helper that calls a scipy loop on `lanes` elements (1, or SYMC_W of vd lanes); on float
    lanes (`real`) the double loop on the lanes as doubles, rounded back (what scipy's own float loops do)."""
    module, ufunc, types, out = f.scipy
    ins, outs = types.split("->")
    one = lanes == "1"
    widened = not one and real is not F64
    lines, pointers = [], []
    for k, t in enumerate(ins):
        if t == "d" and widened:
            lines.append(f"double d{k}[SYMC_W];")
            lines.append(f"for (int l = 0; l < SYMC_W; ++l) d{k}[l] = a{k}[l];")
            pointers.append(f"(char *)d{k}")
        elif t == "d":
            pointers.append(f"(char *)&a{k}")
        elif one:
            lines.append(f"int64_t i{k} = symc_sp_long(a{k});")
            pointers.append(f"(char *)&i{k}")
        else:
            lines.append(f"int64_t i{k}[SYMC_W];")
            lines.append(f"for (int l = 0; l < SYMC_W; ++l) i{k}[l] = symc_sp_long(a{k}[l]);")
            pointers.append(f"(char *)i{k}")
    if widened:
        lines.append(f"double {', '.join(f'r{k}[SYMC_W]' for k in range(len(outs)))};")
        pointers += [f"(char *)r{k}" for k in range(len(outs))]
    else:
        kind = "double" if one else "vd"
        lines.append(f"{kind} {', '.join(f'r{k}' for k in range(len(outs)))};")
        pointers += [f"(char *)&r{k}" for k in range(len(outs))]
    step = "0" if one else "8"
    lines += [f"char *args[{len(pointers)}] = {{{', '.join(pointers)}}};",
              f"const intptr_t n = {lanes}, steps[{len(pointers)}] = {{{', '.join([step] * len(pointers))}}};",
              f"{scipy_loop(f)}(args, &n, steps, {scipy_base(f)}_data);"]
    if widened:
        lines += ["vd r;", f"for (int l = 0; l < SYMC_W; ++l) r[l] = ({real.c})r{out}[l];", "return r;"]
    else:
        lines.append(f"return r{out};")
    return "\n".join(f"    {line}" for line in lines)


def scipy_helpers(vector: bool, real: Real = F64) -> dict[str, str]:
    """name → C text of the helpers of scipy's functions: the loops' pointers and one-element calls
    (`vector`: the block calls, which emit/vector.py registers, on `real` lanes).  A one-element call takes
    and returns doubles whatever the kernel's type: C converts a float argument and result."""
    out: dict[str, str] = {}
    for f in TABLE_ENTRIES:
        if f.scipy is None:
            continue
        module, ufunc, types, _ = f.scipy
        ins = types.split("->")[0]
        if vector:
            params = ", ".join(f"vd a{k}" for k in range(len(ins)))
            out[scipy_name(f, True)] = (f"static inline vd {scipy_name(f, True)}({params})\n{{\n"
                                        f"    /* {module}.{ufunc}, its loop {types}: one call on the block's lanes */\n"
                                        f"{_scipy_call(f, 'SYMC_W', real)}\n}}\n")
            continue
        out.setdefault(scipy_loop(f), f"/* {module}.{ufunc}: its ufunc loop {types} and the loop's data, set by "
                                      f"{SCIPY_SETTER} when the library is loaded */\n"
                                      f"static void (*{scipy_loop(f)})(char **, const intptr_t *, const intptr_t *, "
                                      f"void *);\nstatic void *{scipy_base(f)}_data;\n")
        params = ", ".join(f"double a{k}" for k in range(len(ins)))
        out[scipy_name(f)] = (f"static double {scipy_name(f)}({params})\n{{\n"
                              f"    /* {module}.{ufunc}, its loop {types}, on one element */\n"
                              f"{_scipy_call(f, '1')}\n}}\n")
    return out if vector else {"symc_sp_long": _TO_LONG, **out}


HELPERS.update(scipy_helpers(vector=False))
HELPERS.update(complex_calls.helpers(vector=False))  # complex values' loops (emit/complex_calls.py)


@functools.cache
def helpers(real: Real = F64) -> dict[str, str]:
    """`HELPERS` for a kernel of `real` type: the same names, the files of emit/csrc/scalar/ typed (complex values
    are computed in double kernels only; scipy's one-element calls are doubles in both)."""
    if real is F64:
        return HELPERS
    return {name: real.typed(c_text(f"scalar/{name}.h")) if name in _SCALAR_FILES else text
            for name, text in HELPERS.items()}

# the loops a kernel's helpers call: name → (module, ufunc, loop types), in the registry's order
SCIPY_LOOPS: dict[str, tuple[str, str, str]] = {scipy_loop(f): f.scipy[:3] for f in TABLE_ENTRIES
                                                if f.scipy is not None}
SCIPY_LOOPS.update(complex_calls.loops())


def scipy_setter(loops: list[str]) -> str:
    """`symc_scipy_set(n, loops, data)`: the kernel's loop pointers, in the order of its symc_info "scipy"."""
    lines = [f"int {SCIPY_SETTER}(int64_t n, void *const *loops, void *const *data)", "{",
             "    /* scipy.special's ufunc loops, as jit/scipy_loops.py finds them, in symc_info's \"scipy\" order */",
             f"    if (n != {len(loops)}) return 1;"]
    for k, name in enumerate(loops):
        lines.append(f"    *(void **)&{name} = loops[{k}]; {name[:-len('_loop')]}_data = data[{k}];")
    return "\n".join([*lines, "    return 0;", "}", ""])

_CALL = re.compile(r"\b([A-Za-z_]\w*)\s*\(")
_LARGEST_EXACT_INT = 2**53
_LARGEST_EXACT_FLOAT = 2**24


def helpers_for(text: str, registry: dict[str, str] = HELPERS) -> list[str]:
    """The registry's helpers that `text` (or a helper it pulls in) calls, each after those it calls."""
    order: list[str] = []
    seen: set[str] = set()

    def visit(name: str) -> None:
        if name in seen:
            return
        seen.add(name)
        for dep in sorted(set(_CALL.findall(registry[name])) & registry.keys() - {name}, key=list(registry).index):
            visit(dep)
        order.append(name)

    called = set(_CALL.findall(text))
    for name in registry:
        if name in called:
            visit(name)
    return order


class SymcompileCPrinter(C99CodePrinter):
    """C99 for symcompile kernels; the overrides are listed in the module docstring."""

    def __init__(self, settings: dict | None = None, real: Real = F64):
        super().__init__(settings or {})
        self._not_supported: set = set()
        self._number_symbols: set = set()
        self.real = real  # the kernel's real type (emit/reals.py): its literals and libm's names
        self._one = real.literal(1.0)

    def _operands_only(self, expr: sp.Basic) -> bool:
        return all(isinstance(a, (sp.Symbol, sp.Number)) for a in expr.args)

    def _print_Add(self, expr: sp.Add) -> str:
        if not self._operands_only(expr):
            return super()._print_Add(expr)
        text = self._print(expr.args[0])
        for a in expr.args[1:]:
            if isinstance(a, sp.Number) and a < 0:
                text += f" - {self._print(-a)}"
            else:
                text += f" + {self._print(a)}"
        return text

    def _print_Mul(self, expr: sp.Mul) -> str:
        coefficient, rest = expr.as_coeff_Mul()
        if coefficient.is_Rational and not coefficient.is_Integer and coefficient.q & (coefficient.q - 1):
            # x/7 is a division by 7, not a product with 1/7 rounded (which differs in the last bit for a
            # third of x); a power-of-two denominator is an exact product and stays one
            numerator = rest if coefficient.p == 1 else sp.Mul(coefficient.p, rest, evaluate=False)
            return f"({self._print(numerator)})/{self._number(coefficient.q, 1)}"
        if not self._operands_only(expr):
            return super()._print_Mul(expr)
        args = list(expr.args)
        sign = ""
        if args[0] == -1 and len(args) > 1:
            sign, args = "-", args[1:]
        return sign + "*".join(self._factor(a) for a in args)

    def _factor(self, a: sp.Basic) -> str:
        text = self._print(a)
        return f"({text})" if isinstance(a, sp.Number) and (a < 0 or not a.is_Integer) else text

    def _print_Float(self, expr: sp.Float) -> str:
        cache = self.__dict__.setdefault("_floats", {})
        text = cache.get(expr)
        if text is None and self.real is not F64:
            text = cache[expr] = self._number_of(float(expr))
        if text is None:
            text = super()._print_Float(expr)
            # sympy prints a Float's decimal digits rounded to 17, which C rounds again to a double: a
            # number just past a halfway point between two doubles came out as the lower one.  Where
            # that text is not the correctly rounded double (float()'s, lambdify's), print that double.
            value = float(expr)
            if math.isfinite(value) and _parsed(text) != value:
                text = repr(value)
            cache[expr] = text
        return text

    def code(self, expr: sp.Basic) -> str:
        """One expression as C, without `doprint`'s per-call set-up (an emitter prints each assignment)."""
        text = self._print(expr)
        if self._not_supported:
            raise ValueError(f"no C form for {sorted(map(str, self._not_supported))}")
        return text

    def _print_Piecewise(self, expr: sp.Piecewise) -> str:
        *cases, (last_expr, _) = live_cases(expr)
        text = self._operand(last_expr)
        for value, cond in reversed(cases):
            text = self._select(cond, value, text)
        return text

    def _select(self, cond: sp.Basic, value: sp.Basic, otherwise: str) -> str:
        return f"({self._print(cond)} ? {self._print(value)} : {otherwise})"

    def _print_Pow(self, expr: sp.Pow) -> str:
        base, exp = expr.args
        if exp.is_Integer and 1 <= abs(int(exp)) <= MAX_UNROLLED_POWER:
            factor = self.parenthesize(base, PRECEDENCE["Mul"])
            if exp < -1:
                # (1/x)·(1/x)…, not 1/(x·x…): x·x overflows (1/inf = 0) where x**-2 is a subnormal, and is a
                # subnormal, short of bits, where x**-2 is still a double near the top of the range
                return "(" + "*".join([f"({self._one}/{factor})"] * -int(exp)) + ")"
            product = "*".join([factor] * abs(int(exp)))
            if exp < 0:
                return f"{self._one}/({product})"
            # parenthesised: the stock Mul printer puts a lone Pow after "/" unparenthesised (a/x*x)
            return product if exp == 1 else f"({product})"
        if exp.is_Integer and 0 < int(exp) <= MAX_POWI:
            # a negative power beyond the products is libm's pow: 1/x**n overflows x**n first (x**-1024 at 2
            # would be 0, not 5.6e-309) and (1/x)**n compounds 1/x's rounding n times
            return self._powi(base, int(exp))
        sqrt, pow_ = self.real.libm("sqrt"), self.real.libm("pow")
        if is_half(exp):
            return f"{sqrt}({self._print(base)})"
        if exp == sp.Rational(-1, 2):
            return f"{self._one}/{sqrt}({self._print(base)})"
        if not exp.is_number:
            return self._symbolic_pow(base, exp)
        return f"{pow_}({self._print(base)}, {self._print(exp)})"

    def _powi(self, base: sp.Basic, n: int) -> str:
        return f"symc_powi({self._print(base)}, {n})"

    def _symbolic_pow(self, base: sp.Basic, exp: sp.Basic) -> str:
        return f"symc_pow({self._print(base)}, {self._print(exp)})"

    MAX_FUNCTION, MIN_FUNCTION = "symc_max", "symc_min"

    def _operand(self, expr: sp.Basic) -> str:
        return self._print(expr)

    def _fold(self, name: str, args: tuple[sp.Basic, ...]) -> str:
        text = self._operand(args[-1])
        for arg in reversed(args[:-1]):
            text = f"{self._fold_call(name, arg)}({self._operand(arg)}, {text})"
        return text

    def _fold_call(self, name: str, arg: sp.Basic) -> str:
        """The function that folds `arg` into a Max/Min (the vector printer's differs for a number)."""
        return name

    def _print_Max(self, expr: sp.Max) -> str:
        return self._fold(self.MAX_FUNCTION, expr.args)

    def _print_Min(self, expr: sp.Min) -> str:
        return self._fold(self.MIN_FUNCTION, expr.args)

    def _print_Integer(self, expr: sp.Integer) -> str:
        if abs(int(expr)) > (_LARGEST_EXACT_INT if self.real is F64 else _LARGEST_EXACT_FLOAT):
            return self._number(int(expr), 1)  # what numpy makes of a Python int that large (inf beyond range)
        return super()._print_Integer(expr)

    def _print_Rational(self, expr: sp.Rational) -> str:
        if self.real is not F64:
            return self._number(expr.p, expr.q)  # numpy's float32 of the Python float p/q
        if max(abs(expr.p), expr.q) > _LARGEST_EXACT_INT:
            return _double(expr.p, expr.q)  # p.0/q.0 would round p and q first (inf/inf: NaN)
        return super()._print_Rational(expr)

    def _number(self, p: int, q: int) -> str:
        """p/q as a literal of the kernel's type: the correctly rounded double (Python's int true division),
        rounded again to float32 in a float kernel (numpy's float32 of that Python float); ±inf beyond range."""
        if self.real is F64:
            return _double(p, q)
        try:
            value = p / q
        except OverflowError:
            value = math.inf if (p < 0) == (q < 0) else -math.inf
        return self._number_of(value)

    def _number_of(self, value: float) -> str:
        text = self.real.literal(value)
        return text if value >= 0 or math.isnan(value) else f"({text})"

    def _print_Exp1(self, expr) -> str:
        return self._number_of(math.e) if self.real is not F64 else super()._print_Exp1(expr)

    def _print_Pi(self, expr) -> str:
        return self._number_of(math.pi) if self.real is not F64 else super()._print_Pi(expr)

    def _print_BooleanTrue(self, expr) -> str:
        return "1"

    def _print_BooleanFalse(self, expr) -> str:
        return "0"

    def _print_table_function(self, expr: sp.Basic) -> str:
        """A function of the one table (symcompile/mathfunctions.py): its C form (libm's of the kernel's type)."""
        f = TABLE[type(expr)]
        args = f.c_args(expr.args) if f.c_args else expr.args
        return f"{c_name(f, self.real)}({', '.join(self._print(a) for a in args)})"

    def _print_CarriedBase(self, expr: sp.Basic) -> str:
        """A function the kernel defines itself (a user's C, a Sum's loop: emit/carried.py)."""
        return f"{type(expr).c_name}({', '.join(self._print(a) for a in expr.args)})"

    def _print_isnan(self, expr: sp.Basic) -> str:
        """numpy's isnan: x != x (an int 0/1, as every truth value; C's isnan may give any nonzero)."""
        x = self._print(expr.args[0])
        return f"({x} != {x})"

    def _print_isinf(self, expr: sp.Basic) -> str:
        huge = self.real.literal(math.inf)
        return f"({self.real.libm('fabs')}({self._print(expr.args[0])}) == {huge})"

    def _print_ComplexCallBase(self, expr: sp.Basic) -> str:
        """One part of a complex ufunc loop's value (complexparts.py): its helper, emit/complex_calls.py."""
        name = complex_calls.helper_name(expr.loop, expr.part)
        return f"{name}({', '.join(self._print(a) for a in expr.args)})"

    def _print_NumberSymbol(self, expr: sp.NumberSymbol) -> str:
        if self.real is not F64:
            return self._number_of(float(expr.evalf(20)))
        return repr(float(expr.evalf(20)))  # reached for constants other than pi and E (M_PI, M_E)


for _f in TABLE_ENTRIES:
    if _f.rewrite is None:
        setattr(SymcompileCPrinter, f"_print_{_f.name}", SymcompileCPrinter._print_table_function)


def ccode(expr: sp.Basic) -> str:
    return SymcompileCPrinter().code(expr)


def live_cases(expr: sp.Piecewise) -> list[tuple[sp.Basic, sp.Basic]]:
    """A Piecewise's (value, condition) cases as they are printed, the last one's condition True.

    A case reached only where the one before is false, on the negation of that one's condition, is
    always taken: it becomes the last, and what follows it is dead (the checker's two colours).  Only
    a literal Not counts: SymPy's Not(x < 0) is x >= 0, which a NaN x does not satisfy.
    """
    *cases, (last_expr, last_cond) = expr.args
    if last_cond != sp.true:
        raise ValueError("Piecewise without a final True branch cannot be printed as C")
    for k in range(1, len(cases)):
        if _negates(cases[k][1], cases[k - 1][1]) or _negates(cases[k - 1][1], cases[k][1]):
            return [*cases[:k], (cases[k][0], sp.true)]
    return [*cases, (last_expr, sp.true)]


def _negates(a: sp.Basic, b: sp.Basic) -> bool:
    """Whether `a` is literally Not(`b`) (true exactly where `b` is false, NaN or not)."""
    return isinstance(a, sp.Not) and a.args[0] == b


def _parsed(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:  # HUGE_VAL, a macro
        return None


def _double(p: int, q: int) -> str:
    """p/q as a C double literal, correctly rounded (Python's int true division), ±HUGE_VAL beyond range."""
    try:
        return repr(p / q)
    except OverflowError:
        return "HUGE_VAL" if (p < 0) == (q < 0) else "(-HUGE_VAL)"


def is_half(exp: sp.Basic) -> bool:
    """1/2 or the Float 0.5: a square root, as numpy's power takes x**0.5 (NaN at -inf and -0 at -0, where
    C's pow gives +inf and +0)."""
    return exp == sp.S.Half or (exp.is_Float and exp == 0.5)
