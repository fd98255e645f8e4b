"""Response surfaces of a table of runs: least-squares fit of a model formula (seed 4.3, Eq. 4.2 and 4.3).

The seed correlates the MSE of its 27 cutting runs (Table 4-1: 3 cutter
speeds x 3 cutter masses x 3 vertical loads) with the factors by a
polynomial with an interaction, Eq. (4.2), and, once the peak amplitude of
the cutter's vertical velocity is taken as a factor, with a square as well,
Eq. (4.3).  Here such a model is a formula in the Wilkinson notation of
statsmodels' formula API (patsy): ``"mse_MPa ~ vertical_load_kN + vx_m_per_s
+ cutter_mass_t + cutter_mass_t:vx_m_per_s"``; ``a:b`` is the product term,
``a*b`` expands to ``a + b + a:b``, ``I(a**2)`` is a square and ``I(1000 *
a)`` a unit change.  Terms name the table's columns.

The units of Eq. (4.2).  The seed says "SI units", but the printed
coefficients are those of MSE in MPa, vertical load F_y in kN, V_x in m/s,
and the cutter mass M in *kg* in the linear term but in *t* (tonnes,
Table 4-1's unit) in the interaction M V_x: fitting Table 4-1 that way gives
2.5718 + 0.14742 F_y + 4.4711 V_x - 0.00028006 M[kg] + 0.30778 M[t] V_x,
the printed 2.571, 0.147, 4.471, -0.00028, 0.307 cut (not rounded) to the
printed digits.  With M in t throughout, the mass coefficient is -0.28006
per t; with kg throughout, the interaction would print 0.000308.
:data:`EQ_4_2` is that formula on Table 4-1's columns.
"""

from __future__ import annotations

import io
import tokenize
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import statsmodels.formula.api as smf

__all__ = ["ResponseSurface", "fit_response_surface", "EQ_4_2", "EQ_4_3", "FORMULA_FUNCTIONS"]

# Eq. (4.2) on the columns of reference/table_4_1_cutting_doe.csv, mass terms in the seed's mixed units.
EQ_4_2 = "mse_MPa ~ vertical_load_kN + vx_m_per_s + I(1000 * cutter_mass_t) + cutter_mass_t:vx_m_per_s"
# Eq. (4.3): vy_amplitude_m_per_s is the peak amplitude of the cutter's vertical velocity spectrum
# (spectra.spectral_peak of vy).  The seed prints its F_y term as "0.147 x V_y" (same coefficient as
# in Eq. 4.2); read as the vertical load: MSE = -1.923 + 0.147 F_y + 11.304 V_x - 34.793 V_y
# - 479.566 V_y V_x + 17894.507 V_y^2.  That reading agrees with the seed's Figure 4.10b remark: at
# V_x = 1.5 m/s and 125 kN it gives 32.0 MPa at V_y = 2 mm/s, falling to 25.5 MPa at V_y = 21 mm/s.
EQ_4_3 = (
    "mse_MPa ~ vertical_load_kN + vx_m_per_s + vy_amplitude_m_per_s"
    " + vy_amplitude_m_per_s:vx_m_per_s + I(vy_amplitude_m_per_s**2)"
)

# Names a formula may use besides the table's columns: patsy's I() and C(), centring, and numpy's
# elementary functions as np.<name>.  Anything else (strings, other calls, attributes) is refused, so a
# formula passed on from a user cannot run arbitrary Python in patsy's eval.
FORMULA_FUNCTIONS = ("I", "C", "center", "standardize")
NUMPY_FUNCTIONS = ("log", "log10", "exp", "sqrt", "abs")
FORMULA_OPERATORS = ("~", "+", "-", "*", "/", "**", ":", "(", ")", ",", ".")


@dataclass(frozen=True, eq=False)  # holds arrays: compare fields, not objects
class ResponseSurface:
    """A fitted response surface.

    ``coefficients``: one row per term (index: the term as patsy names it,
    ``Intercept`` first) with ``estimate``, ``std_error``, ``ci_low``,
    ``ci_high`` (two-sided, at ``confidence``) and ``p_value``.
    ``actual`` and ``fitted`` are the response and the model's value for each
    run (predicted against actual, seed Figures 4.3 and 4.9).  ``result`` is
    statsmodels' RegressionResults, for anything further.
    """

    formula: str
    response: str
    coefficients: pd.DataFrame
    r_squared: float
    r_squared_adj: float
    n_runs: int
    residual_std: float
    confidence: float
    actual: np.ndarray
    fitted: np.ndarray
    result: object = field(repr=False, compare=False)

    def predict(self, table: pd.DataFrame) -> np.ndarray:
        """The model's response for each row of ``table`` (same columns as the fit, same units)."""
        _check_formula(self.formula.split("~", 1)[1], table.columns)
        return np.asarray(self.result.predict(table), dtype=float)


def _check_formula(formula: str, columns) -> None:
    """Refuse anything in ``formula`` but column names, numbers, operators and the allowed functions."""
    names = {str(c) for c in columns}
    try:
        tokens = [t for t in tokenize.generate_tokens(io.StringIO(formula.strip()).readline)
                  if t.type not in (tokenize.NEWLINE, tokenize.NL, tokenize.ENDMARKER,
                                     tokenize.INDENT, tokenize.DEDENT)]
    except (tokenize.TokenError, SyntaxError) as err:
        raise ValueError(f"formula {formula!r} does not parse: {err}") from err
    for i, tok in enumerate(tokens):
        before = tokens[i - 1].string if i > 0 else ""
        if tok.type == tokenize.NUMBER or (tok.type == tokenize.ERRORTOKEN and tok.string.isspace()):
            continue
        if tok.type == tokenize.OP and tok.string in FORMULA_OPERATORS:
            if tok.string == "." and not (before == "np" and i + 1 < len(tokens)
                                          and tokens[i + 1].string in NUMPY_FUNCTIONS):
                raise ValueError(f"formula {formula!r}: '.' only in np.<function>; allowed: "
                                 f"np.{', np.'.join(NUMPY_FUNCTIONS)}")
            continue
        if tok.type == tokenize.NAME:
            if tok.string in names or tok.string in FORMULA_FUNCTIONS or tok.string == "np":
                continue
            if before == "." and tok.string in NUMPY_FUNCTIONS:
                continue
            raise ValueError(
                f"formula {formula!r} names {tok.string!r}, which is not a column of the table; "
                f"columns: {', '.join(sorted(names))}; functions: {', '.join(FORMULA_FUNCTIONS)}, "
                f"np.{', np.'.join(NUMPY_FUNCTIONS)}"
            )
        raise ValueError(f"formula {formula!r}: {tok.string!r} is not allowed; allowed: column names, "
                         f"numbers, {' '.join(FORMULA_OPERATORS)} and the functions "
                         f"{', '.join(FORMULA_FUNCTIONS)}, np.{', np.'.join(NUMPY_FUNCTIONS)}")


def fit_response_surface(table: pd.DataFrame, formula: str, *, confidence: float = 0.95) -> ResponseSurface:
    """Ordinary least-squares fit of ``formula`` to the runs in ``table`` (seed 4.3, Eq. 4.2 and 4.3).

    ``formula`` is ``"response ~ terms"`` over the table's columns (see the
    module docstring; :data:`EQ_4_2`, :data:`EQ_4_3`).  Coefficients come with
    t-based confidence intervals at ``confidence``; R^2 and adjusted R^2 are
    statsmodels'.  Raises ValueError for a formula naming anything but
    columns and the allowed functions, a table with missing values in the
    columns used, or fewer runs than terms + 1 (no residual to estimate the
    error from).
    """
    if not isinstance(table, pd.DataFrame):
        raise ValueError(f"table must be a pandas DataFrame, not {type(table).__name__}")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence = {confidence!r}; allowed: between 0 and 1")
    if formula.count("~") != 1:
        raise ValueError(f"formula {formula!r} needs exactly one '~' (response ~ terms)")
    _check_formula(formula, table.columns)
    try:
        model = smf.ols(formula, data=table, missing="raise")
    except Exception as err:  # patsy's and statsmodels' own errors say what is wrong; add the formula
        raise ValueError(f"formula {formula!r} on the table's columns: {err}") from err
    n_terms = model.exog.shape[1]
    if model.nobs <= n_terms:
        raise ValueError(f"{int(model.nobs)} runs cannot fit {n_terms} coefficients with an error estimate; "
                         f"need at least {n_terms + 1} runs")
    if np.linalg.matrix_rank(model.exog) < n_terms:
        raise ValueError(f"formula {formula!r}: its terms are linearly dependent on these runs "
                         f"(a factor held constant, or a term repeated); coefficients are not identifiable")
    result = model.fit()
    ci = result.conf_int(alpha=1.0 - confidence)
    coefficients = pd.DataFrame({
        "estimate": result.params,
        "std_error": result.bse,
        "ci_low": ci[0],
        "ci_high": ci[1],
        "p_value": result.pvalues,
    })
    coefficients.index.name = "term"
    return ResponseSurface(
        formula=formula,
        response=str(model.endog_names),
        coefficients=coefficients,
        r_squared=float(result.rsquared),
        r_squared_adj=float(result.rsquared_adj),
        n_runs=int(model.nobs),
        residual_std=float(np.sqrt(result.scale)),
        confidence=float(confidence),
        actual=np.asarray(model.endog, dtype=float),
        fitted=np.asarray(result.fittedvalues, dtype=float),
        result=result,
    )
