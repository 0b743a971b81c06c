"""Constrained consequents, Eqs. (13)-(14): cvxpy + Clarabel."""

import pickle

import numpy as np
import pytest

from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.datasets import make_letter_demos
from t2fmp_sklearn.fuzzy import (
    LinearConstraint,
    OutputBounds,
    SlopeBounds,
    refit_consequents,
)
from t2fmp_sklearn.fuzzy._constraints import reduce_rows

CONSEQUENTS = ["local", "global"]


@pytest.fixture(scope="module")
def letter():
    return make_letter_demos("A", n_demos=5, random_state=0)


def _fit(letter, consequent, constraints, n_clusters=6):
    X, y, groups = letter
    return Type2FuzzyRegressor(
        n_clusters, consequent=consequent, constraints=constraints, random_state=0
    ).fit(X, y, groups=groups)


@pytest.mark.parametrize("consequent", CONSEQUENTS)
def test_inactive_constraints_reproduce_the_unconstrained_fit(letter, consequent):
    free = _fit(letter, consequent, None)
    loose = _fit(
        letter,
        consequent,
        [OutputBounds(-1e4, 1e4, output=0), SlopeBounds(-1e4, 1e4, output=1)],
    )
    for a, b in zip(free.models_, loose.models_, strict=True):
        np.testing.assert_allclose(b.lower_coef, a.lower_coef, atol=1e-6)
        np.testing.assert_allclose(b.upper_coef, a.upper_coef, atol=1e-6)


@pytest.mark.parametrize("consequent", CONSEQUENTS)
def test_output_bounds_hold_at_every_input_of_the_range(letter, consequent):
    model = _fit(letter, consequent, [OutputBounds(-2.0, 2.5, output=0)])
    free = _fit(letter, consequent, None)
    X = letter[0]
    T = np.linspace(X.min(), X.max(), 5000)[:, None]  # the training input range
    assert free.predict(T)[:, 0].max() > 2.5  # the bounds are active
    x = model.predict(T)[:, 0]
    assert x.min() >= -2.0 - 1e-6 and x.max() <= 2.5 + 1e-6
    # Every local model (lower and upper) is inside the bounds over the range.
    m = model.models_[0]
    for coef in (m.lower_coef, m.upper_coef):
        local = np.c_[np.ones(len(T)), T] @ coef.T
        assert local.min() >= -2.0 - 1e-6 and local.max() <= 2.5 + 1e-6
    # The other output is untouched.
    np.testing.assert_allclose(model.predict(T)[:, 1], free.predict(T)[:, 1])


@pytest.mark.parametrize("consequent", CONSEQUENTS)
def test_slope_bounds_limit_local_velocities(letter, consequent):
    model = _fit(
        letter, consequent, [SlopeBounds(-4.0, 4.0, output=1, rules=[1, 2, 3])]
    )
    m = model.models_[1]
    for coef in (m.lower_coef, m.upper_coef):
        assert np.all(np.abs(coef[[1, 2, 3], 1]) <= 4.0 + 1e-6)
    free = _fit(letter, consequent, None).models_[1]
    assert np.abs(free.lower_coef[[1, 2, 3], 1]).max() > 4.0  # active


@pytest.mark.parametrize("consequent", CONSEQUENTS)
def test_raw_rows_and_the_bound_selector(letter, consequent):
    # Intercept of the upper coefficients of rule 0 at least 5.
    model = _fit(
        letter,
        consequent,
        [LinearConstraint([[1.0, 0.0]], [5.0], output=0, rules=0, bound="upper")],
    )
    assert model.models_[0].upper_coef[0, 0] >= 5.0 - 1e-6


@pytest.mark.parametrize("consequent", CONSEQUENTS)
def test_infeasible_constraints_name_output_and_rule(letter, consequent):
    impossible = LinearConstraint(
        [[1.0, 0.0], [-1.0, 0.0]], [1.0, 0.0], output=1, rules=[3]
    )  # a_0 >= 1 and a_0 <= 0
    with pytest.raises(ValueError, match=r"output 1 .*rule\(s\) \[3\]"):
        _fit(letter, consequent, [impossible])


def test_constraint_validation(letter):
    with pytest.raises(ValueError, match="names output 2"):
        _fit(letter, "global", [OutputBounds(0, 1, output=2)])
    with pytest.raises(ValueError, match="lower=1 > upper=0"):
        _fit(letter, "global", [OutputBounds(1, 0)])
    with pytest.raises(ValueError, match="shape"):
        _fit(letter, "global", [LinearConstraint([[1.0, 0.0, 0.0]], [0.0])])
    with pytest.raises(ValueError, match="out of range"):
        _fit(letter, "global", [SlopeBounds(0, 1, rules=[99])])
    with pytest.raises(TypeError, match="constraints must be"):
        _fit(letter, "global", ["x >= 0"])


def test_fitted_state_holds_no_solver_objects(letter):
    model = _fit(letter, "global", [OutputBounds(-2.0, 2.5, output=0)])
    blob = pickle.dumps(model)
    assert b"cvxpy" not in blob
    np.testing.assert_array_equal(
        pickle.loads(blob).predict(letter[0][:50]), model.predict(letter[0][:50])
    )


def test_reduce_rows_merges_duplicates_and_keeps_the_tightest():
    C = np.array([[1.0, 0.0], [2.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    d = np.array([1.0, 4.0, -1.0, -3.0])
    reduced_C, reduced_d, infeasible = reduce_rows(C, d)
    assert not infeasible
    assert reduced_C.shape == (2, 2)
    rows = {tuple(c): v for c, v in zip(reduced_C, reduced_d, strict=True)}
    assert rows[(1.0, 0.0)] == 2.0 and rows[(0.0, 1.0)] == -1.0
    assert reduce_rows(np.zeros((1, 2)), np.array([1.0]))[2]  # 0 >= 1


@pytest.mark.parametrize("consequent", CONSEQUENTS)
def test_refit_consequents_keeps_antecedents(letter, consequent):
    X, y, groups = letter
    base = _fit(letter, consequent, None)
    # The demonstrations weigh as in the fit (demonstration_weights_).
    same = refit_consequents(base, X, y, groups=groups)
    for a, b in zip(base.models_, same.models_, strict=True):
        np.testing.assert_allclose(b.lower_coef, a.lower_coef, rtol=1e-8, atol=1e-8)
        assert b.centers is a.centers
    bounds = [OutputBounds(-2.0, 2.5, output=0)]
    refitted = refit_consequents(base, X, y, constraints=bounds, groups=groups)
    direct = _fit(letter, consequent, bounds)
    np.testing.assert_allclose(refitted.predict(X), direct.predict(X), atol=1e-6)
    assert refitted.constraints == bounds and base.constraints is None
    assert base.predict(X).max() > refitted.predict(X)[:, 0].max()  # base untouched
    with pytest.raises(ValueError, match="3 output"):
        refit_consequents(base, X, np.c_[y, y[:, 0]])


# Equalities: lower == upper. Solved as two opposite inequalities, they have no
# strictly feasible point: the interior-point solver called them infeasible, or
# failed with its own error.
EQUALITIES = [
    SlopeBounds(0.0, 0.0, output=0),
    OutputBounds(-2.0, -2.0, output=0),
    OutputBounds(0.2, 0.2, output=1),
    OutputBounds(0.2, 0.2, output=1, rules=[0, 2]),
]


@pytest.mark.parametrize("consequent", CONSEQUENTS)
@pytest.mark.parametrize("equality", EQUALITIES, ids=repr)
def test_feasible_equalities_are_met(letter, consequent, equality):
    X = letter[0]
    model = _fit(letter, consequent, [equality], n_clusters=3)
    m = model.models_[equality.output]
    rules = np.arange(m.n_rules) if equality.rules is None else equality.rules
    box = np.c_[np.ones(2), [X.min(), X.max()]]
    for coef in (m.lower_coef[rules], m.upper_coef[rules]):
        if isinstance(equality, SlopeBounds):
            np.testing.assert_allclose(coef[:, 1], 0.0, atol=1e-8)
        else:  # the local outputs at both ends of the input range
            np.testing.assert_allclose(coef @ box.T, equality.lower, atol=1e-8)
    assert np.all(np.isfinite(model.predict(X)))


def test_equalities_and_inequalities_together(letter):
    model = _fit(
        letter,
        "global",
        [SlopeBounds(0.0, 0.0, output=1, rules=[2]), OutputBounds(-6.0, 6.0, output=1)],
    )
    m = model.models_[1]
    np.testing.assert_allclose(m.lower_coef[2, 1], 0.0, atol=1e-8)
    T = np.linspace(letter[0].min(), letter[0].max(), 500)[:, None]
    local = np.c_[np.ones(len(T)), T] @ np.r_[m.lower_coef, m.upper_coef].T
    assert local.min() >= -6.0 - 1e-6 and local.max() <= 6.0 + 1e-6


@pytest.mark.parametrize(
    ("constraint", "error", "match"),
    [
        (OutputBounds(lower=np.nan), ValueError, "OutputBounds: lower must be"),
        (SlopeBounds(upper=np.nan), ValueError, "SlopeBounds: upper must be"),
        (OutputBounds(lower=np.inf), ValueError, "lower=inf can never hold"),
        (SlopeBounds(upper=-np.inf), ValueError, "upper=-inf can never hold"),
        (OutputBounds(lower="0"), TypeError, "lower must be a real number"),
        (
            LinearConstraint([[1.0, np.inf]], [0.0], output=1),
            ValueError,
            r"LinearConstraint \(output 1\): A and b must be finite",
        ),
        (
            LinearConstraint([[1.0, 0.0]], [np.nan]),
            ValueError,
            "A and b must be finite",
        ),
        (LinearConstraint([["a", 0.0]], [0.0]), ValueError, "must be numeric"),
        (
            OutputBounds(0, 1, input_range=[0, 1, 2]),
            ValueError,
            r"input_range must have shape \(2, n_inputs\) = \(2, 1\)",
        ),
        (OutputBounds(0, 1, input_range=[[0, 1]]), ValueError, r"got shape \(1, 2\)"),
        (OutputBounds(0, 1, input_range=[0, np.inf]), ValueError, "must be finite"),
        (OutputBounds(0, 1, input_range=[2, 1]), ValueError, "low > high"),
        (SlopeBounds(0, 1, feature=1), ValueError, r"an int in \[0, 1\)"),
        (SlopeBounds(0, 1, feature=0.5), ValueError, "feature must be an int"),
        (SlopeBounds(0, 1, rules=[0.5]), TypeError, "rules must be None"),
        (SlopeBounds(0, 1, output="1"), TypeError, "output must be an int"),
        (OutputBounds(0, 1, bound="middle"), ValueError, "bound must be one of"),
    ],
    ids=repr,
)
def test_bad_constraints_name_themselves(letter, constraint, error, match):
    for consequent in CONSEQUENTS:
        with pytest.raises(error, match=match):
            _fit(letter, consequent, [constraint], n_clusters=3)


def test_infinite_bounds_on_their_own_side_are_no_bounds(letter):
    free = _fit(letter, "global", None, n_clusters=3)
    open_ended = _fit(
        letter,
        "global",
        [OutputBounds(-np.inf, np.inf), SlopeBounds(lower=-np.inf, output=1)],
        n_clusters=3,
    )
    X = letter[0]
    np.testing.assert_array_equal(open_ended.predict(X), free.predict(X))


@pytest.mark.parametrize("consequent", CONSEQUENTS)
def test_contradictory_lower_and_upper_constraints_raise(letter, consequent):
    # a̲_0 >= 5 and ā_0 <= 0 for rule 2: the rule's interval would be inverted.
    contradiction = [
        LinearConstraint([[1.0, 0.0]], [5.0], output=0, rules=2, bound="lower"),
        LinearConstraint([[-1.0, 0.0]], [0.0], output=0, rules=2, bound="upper"),
    ]
    with pytest.raises(ValueError, match=r"output 0 .*rule\(s\) \[2\]"):
        _fit(letter, consequent, contradiction)
    # Compatible bounds on each side (a̲_0 >= 0, ā_0 <= 5) are accepted.
    compatible = [
        LinearConstraint([[1.0, 0.0]], [0.0], output=0, rules=2, bound="lower"),
        LinearConstraint([[-1.0, 0.0]], [-5.0], output=0, rules=2, bound="upper"),
    ]
    m = _fit(letter, consequent, compatible).models_[0]
    assert m.lower_coef[2, 0] >= -1e-8 and m.upper_coef[2, 0] <= 5.0 + 1e-8


def test_reduce_rows_detects_opposite_rows_that_cannot_hold():
    C = np.array([[1.0, 0.0], [-2.0, 0.0], [0.0, 1.0]])
    assert reduce_rows(C, np.array([1.0, 0.0, 0.0]))[2]  # x >= 1 and x <= 0
    assert not reduce_rows(C, np.array([1.0, -2.0, 0.0]))[2]  # x = 1


def test_split_equalities_finds_the_equalities_among_the_rows():
    from t2fmp_sklearn.fuzzy._constraints import split_equalities

    C = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 2.0], [0.0, -1.0], [1.0, 1.0]])
    d = np.array([0.5, -0.5, 2.0, -3.0, 0.0])  # x = 0.5, 1 <= y <= 3, x + y >= 0
    C_in, d_in, E, f, infeasible = split_equalities(C, d)
    assert not infeasible
    sign = np.sign(E[0, 0])  # either of the two opposite rows states it
    np.testing.assert_allclose(sign * E, [[1.0, 0.0]])
    np.testing.assert_allclose(sign * f, [0.5])
    assert C_in.shape == (3, 2)  # the slab 1 <= y <= 3 stays two inequalities
    rows = {tuple(np.round(c, 6)): v for c, v in zip(C_in, d_in, strict=True)}
    assert rows[(0.0, 1.0)] == pytest.approx(1.0)
    assert rows[(0.0, -1.0)] == pytest.approx(-3.0)


def test_solver_failures_name_the_problem(monkeypatch):
    import cvxpy as cp

    from t2fmp_sklearn.fuzzy import _constraints

    def fail(*args, **kwargs):
        raise cp.error.SolverError("numerical trouble")

    monkeypatch.setattr(cp.Problem, "solve", fail)
    with pytest.raises(ValueError, match="output 3, rule 1 failed: .*numerical"):
        _constraints.solve_constrained_lsq(
            np.eye(2),
            np.zeros(2),
            np.array([[1.0, 0.0]]),
            np.array([1.0]),
            describe="output 3, rule 1",
        )


@pytest.mark.filterwarnings("ignore:Solution may be inaccurate")  # max_iter=1
def test_solver_settings_of_one_fit_do_not_leak_into_the_next(letter):
    bounds = [OutputBounds(-2.0, 2.5, output=0)]
    reference = _fit(letter, "global", bounds).predict(letter[0])
    with pytest.raises(ValueError, match="status user_limit"):
        Type2FuzzyRegressor(
            6, constraints=bounds, solver_options={"max_iter": 1}, random_state=0
        ).fit(*letter[:2], groups=letter[2])
    # A warm start would re-use the solver above, with its max_iter.
    after = Type2FuzzyRegressor(
        6, constraints=bounds, solver_options={"warm_start": True}, random_state=0
    ).fit(*letter[:2], groups=letter[2])
    np.testing.assert_array_equal(after.predict(letter[0]), reference)
