"""scikit-learn's estimator checks over every public estimator of the package."""

import inspect

import pytest
from sklearn.base import BaseEstimator
from sklearn.utils.estimator_checks import parametrize_with_checks

import t2fmp_sklearn
from t2fmp_sklearn import Type2FuzzyRegressor
from t2fmp_sklearn.baselines import GMRRegressor
from t2fmp_sklearn.primitives import TrajectoryModulator

# Small, seeded instances per class: the checks fit on tiny data sets, so the
# defaults (8 clusters and more) are reduced where the class has such a parameter.
_INSTANCE_PARAMS = {
    "EnvironmentClassifier": {"n_clusters": 3, "random_state": 0},
    "GKClustering": {"n_clusters": 2, "random_state": 0},
    "GMRRegressor": {"n_components": 2, "init_params": "k-means++", "random_state": 0},
    "KMPRegressor": {
        "n_components": 2,
        "reference": GMRRegressor(init_params="k-means++"),
        "random_state": 0,
    },
    "Type2FuzzyRegressor": {"n_clusters": 2, "random_state": 0},
    "QuaternionTangentSpace": {"quaternion_columns": [0, 1, 2, 3]},
    "ProMPRegressor": {"n_weights_per_dim": 5, "n_iter": 50},
    "DMPRegressor": {"n_weights_per_dim": 5},
    "HSMMRegressor": {"n_states": 2},
    "TrajectoryModulator": {
        "estimator": Type2FuzzyRegressor(n_clusters=2, random_state=0)
    },
    "TrajectorySuperposition": {
        "estimators": [
            ("fuzzy", Type2FuzzyRegressor(n_clusters=2, random_state=0)),
            (
                "modulated",
                TrajectoryModulator(Type2FuzzyRegressor(n_clusters=3, random_state=0)),
            ),
        ]
    },
}

# Estimators whose generic checks run in their own test module, with the reason.
_CHECKED_ELSEWHERE = {
    # Regulates 2-D or 3-D positions around an obstacle: every fitting check (1 or 5
    # target columns) fails at the validation of y; parametrize_with_checks runs
    # there with its expected failures, and the same conventions are tested on
    # positions.
    "FMPEC": "tests/environment/test_fmpec_checks.py",
}

# The checks that fit on tables of 3 columns, fewer than a quaternion needs: they
# fail at the check of quaternion_columns; tests/orientation/test_tangent.py tests
# the same conventions on pose tables.
_THREE_COLUMN_CHECKS = (
    "check_fit_score_takes_y",
    "check_estimators_overwrite_params",
    "check_dont_overwrite_parameters",
    "check_estimators_fit_returns_self",
    "check_readonly_memmap_input",
    "check_pipeline_consistency",
    "check_estimators_nan_inf",
    "check_estimators_pickle",
    "check_f_contiguous_array_estimator",
    "check_transformer_data_not_an_array",
    "check_transformer_general",
    "check_transformer_preserve_dtypes",
    "check_methods_sample_order_invariance",
    "check_methods_subset_invariance",
    "check_dict_unchanged",
    "check_fit_idempotent",
    "check_fit_check_is_fitted",
    "check_n_features_in",
    "check_fit2d_predict1d",
)

# Checks that are expected to fail, with the reason.
_EXPECTED_FAILED_CHECKS = {
    "QuaternionTangentSpace": {
        name: "the check's data have 3 columns; a quaternion needs 4"
        for name in _THREE_COLUMN_CHECKS
    },
    "EnvironmentClassifier": {
        # The G-K seeding, as for GKClustering below.
        "check_sample_weight_equivalence_on_dense_data": (
            "randomised seeding; equivalence tested with a fixed init instead"
        ),
    },
    "GKClustering": {
        # As for scikit-learn's KMeans: the k-means++ seeding draws differently from
        # weights than from repeated rows, so the runs start (and may end) elsewhere.
        # With a fixed initialisation weights are exactly equivalent to repetition:
        # tests/cluster/test_gk.py::test_integer_sample_weights_equal_repeated_samples.
        "check_sample_weight_equivalence_on_dense_data": (
            "randomised seeding; equivalence tested with a fixed init instead"
        ),
    },
    "TrajectoryModulator": {
        # Its primitive is a Type2FuzzyRegressor: see below.
        "check_sample_weight_equivalence_on_dense_data": (
            "randomised seeding, and repeated rows change the Eq. (8) alignment"
        ),
    },
    "Type2FuzzyRegressor": {
        # The same seeding as GKClustering; besides, membership_spread="auto" aligns
        # samples with identical inputs (Eq. (8)), and repeated rows are aligned
        # copies of themselves, which weights are not.
        "check_sample_weight_equivalence_on_dense_data": (
            "randomised seeding, and repeated rows change the Eq. (8) alignment"
        ),
    },
}


# ProMP, DMP and HSMM learn time-indexed demonstrations: X is one time column,
# and a fit on several columns is refused with a ValueError. These checks fit on
# several columns; the conventions they test are tested on time inputs in
# tests/baselines/test_movement_primitives.py and test_hsmm.py.
_ONE_TIME_COLUMN_CHECKS = (
    "check_dict_unchanged",
    "check_dont_overwrite_parameters",
    "check_dtype_object",
    "check_estimators_dtypes",
    "check_estimators_fit_returns_self",
    "check_estimators_nan_inf",
    "check_estimators_overwrite_params",
    "check_estimators_pickle",
    "check_f_contiguous_array_estimator",
    "check_fit2d_predict1d",
    "check_fit_check_is_fitted",
    "check_fit_idempotent",
    "check_fit_score_takes_y",
    "check_methods_sample_order_invariance",
    "check_methods_subset_invariance",
    "check_n_features_in",
    "check_n_features_in_after_fitting",
    "check_pipeline_consistency",
    "check_positive_only_tag_during_fit",
    "check_readonly_memmap_input",
    "check_regressor_data_not_an_array",
    "check_regressor_multioutput",
    "check_regressors_int",
    "check_regressors_no_decision_function",
    "check_regressors_train",
    "check_supervised_y_2d",
)
for _name in ("ProMPRegressor", "DMPRegressor", "HSMMRegressor"):
    _EXPECTED_FAILED_CHECKS[_name] = dict.fromkeys(
        _ONE_TIME_COLUMN_CHECKS, "fits on several X columns; X must be time alone"
    )
# HSMM reports its EM iterations (n_iter_), which this check fits on iris.
_EXPECTED_FAILED_CHECKS["HSMMRegressor"]["check_non_transformer_estimators_n_iter"] = (
    "fits on several X columns; X must be time alone"
)


def public_estimators():
    """Every public estimator class exported by the package and its subpackages."""
    modules = [t2fmp_sklearn]
    for name in (
        "baselines",
        "cluster",
        "environment",
        "fuzzy",
        "orientation",
        "primitives",
    ):
        modules.append(getattr(__import__(f"t2fmp_sklearn.{name}"), name))
    found = {}
    for module in modules:
        for name in getattr(module, "__all__", []):
            obj = getattr(module, name)
            # Bases such as ``RuleBasedRegressor`` are exported for isinstance
            # checks; only classes that can be fitted are estimators.
            if (
                inspect.isclass(obj)
                and issubclass(obj, BaseEstimator)
                and callable(getattr(obj, "fit", None))
            ):
                found[name] = obj
    return [found[name] for name in sorted(found)]


def _instances():
    for cls in public_estimators():
        if cls.__name__ not in _CHECKED_ELSEWHERE:
            yield cls(**_INSTANCE_PARAMS.get(cls.__name__, {}))


def _expected_failures(estimator):
    return _EXPECTED_FAILED_CHECKS.get(type(estimator).__name__, {})


def test_every_public_estimator_has_check_parameters():
    for cls in public_estimators():
        name = cls.__name__
        assert name in _INSTANCE_PARAMS or name in _CHECKED_ELSEWHERE, (
            f"add {name} to the table"
        )


# Checks whose data make an estimator warn, by class and check: the warning's
# category and message. The checks' random quaternions include one close to 180°
# from their mean rotation, where the tangent chart breaks.
_EXPECTED_WARNINGS = {
    ("QuaternionTangentSpace", "check_n_features_in_after_fitting"): (
        UserWarning,
        "from the mean rotation",
    ),
}


# The checks fit on data without demonstrations and without repeated inputs: the
# T2FMP's warning that Eq. (8) then gives Δμ = 0 is expected here, once per fit.
@pytest.mark.filterwarnings("ignore:membership_spread='auto' without groups")
@parametrize_with_checks(list(_instances()), expected_failed_checks=_expected_failures)
def test_sklearn_compatible_estimator(estimator, check):
    name = getattr(check, "func", check).__name__
    expected = _EXPECTED_WARNINGS.get((type(estimator).__name__, name))
    if expected is None:
        check(estimator)
        return
    category, message = expected
    with pytest.warns(category, match=message):
        check(estimator)


@pytest.mark.parametrize("cls", public_estimators(), ids=lambda c: c.__name__)
def test_constructor_does_no_work(cls):
    """Parameters are stored as given: no validation or computation in __init__."""
    signature = inspect.signature(cls.__init__)
    params = {
        name: object()
        for name, p in signature.parameters.items()
        if name != "self" and p.kind is not p.VAR_KEYWORD
    }
    estimator = cls(**params)
    for name, value in params.items():
        assert getattr(estimator, name) is value
