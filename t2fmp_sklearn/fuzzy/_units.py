"""The units of the identification: standardised data and the exact maps back.

Every step of the identification (:mod:`~t2fmp_sklearn.fuzzy._identification`) runs
on standardised data, ``z = (s - m_s) / σ_s`` per input and ``w = (ξ_r - m_r) / σ_r``
(a :class:`DataUnits` per output), and the model is then stated in the units of the
data by an exact map (:func:`to_data_units`): the memberships of Eq. (15) are
ratios of distances, unchanged when every distance is scaled by one factor, and the
coefficients map linearly. So the fit does not depend on the units or origin of the
data (seconds or milliseconds, a time stamp of 1.7e9 s, metres or millimetres), and
the ridge and solver tolerances act on numbers of order one.
"""

from typing import NamedTuple

import numpy as np

from .._fuzzy_math import check_representable, log_gain, standardization


class DataUnits(NamedTuple):
    """Origin and unit of the inputs and of one output: ``z = (s - x_mean) /
    x_scale``, ``w = (ξ - y_mean) / y_scale``.

    Attributes
    ----------
    x_mean, x_scale : ndarray of shape (n_inputs,)
    y_mean, y_scale : float
    """

    x_mean: np.ndarray
    x_scale: np.ndarray
    y_mean: float
    y_scale: float


def data_units(X, Y):
    """The :class:`DataUnits` of every output column, after a representability check.

    Parameters
    ----------
    X : ndarray of shape (n_samples, n_inputs)
        Training inputs.
    Y : ndarray of shape (n_samples, n_outputs)
        Training outputs, each standardised on its own.

    Returns
    -------
    units : list of DataUnits
        One per output.

    Raises
    ------
    ValueError
        If the spread of a column of ``X`` or ``Y`` has no normal float64 square
        (:func:`~t2fmp_sklearn._fuzzy_math.check_representable`).
    """
    x_mean, x_scale = standardization(X)
    y_mean, y_scale = standardization(Y)
    check_representable(x_scale, "X")
    check_representable(y_scale, "y")
    return [
        DataUnits(x_mean, x_scale, float(m), float(s))
        for m, s in zip(y_mean, y_scale, strict=True)
    ]


def input_transform(mean, scale):
    """``T`` with ``a_original = T a_standardised`` for ``a = [a_0, a_1..a_I]``."""
    n_inputs = mean.size
    T = np.zeros((n_inputs + 1, n_inputs + 1))
    T[0, 0] = 1.0
    T[0, 1:] = -mean / scale
    T[1:, 1:] = np.diag(1.0 / scale)
    return T


def coefficients_to_data_units(coef, units):
    """Coefficients ``[a_0, a_1..a_I]`` on ``z`` and ``w`` in the data's units.

    Parameters
    ----------
    coef : ndarray of shape (n_rules, n_inputs + 1)
    units : DataUnits

    Returns
    -------
    coef : ndarray of shape (n_rules, n_inputs + 1)
    """
    mapped = units.y_scale * (coef @ input_transform(units.x_mean, units.x_scale).T)
    mapped[:, 0] += units.y_mean
    return mapped


def to_data_units(model, units, antecedent):
    """A model identified on standardised data, stated in the data's units.

    With ``S = diag(σ_s, σ_r)`` and ``m = [m_s; m_r]``: centres ``m + S c``,
    covariances ``S F S``, norm matrices ``det(S)^(2/d) S⁻¹ A S⁻¹`` (so that
    ``det A = ρ`` still, Eq. (6)), and the input norms ``Â`` and softenings ``δ``
    scaled by the gain their definition implies (``det(S)^(2/d)`` for
    ``antecedent="paper"``, ``det(S_s)^(2/I)`` for the marginal norm): every
    squared input distance of Eq. (15) then scales by one factor, which the
    memberships do not see.

    Parameters
    ----------
    model : Type2FuzzyModel
        Identified on ``z`` and ``w``.
    units : DataUnits
    antecedent : {"marginal", "paper"}

    Returns
    -------
    model : Type2FuzzyModel

    Raises
    ------
    ValueError
        If the mapped model does not fit in float64.
    """
    shift = np.append(units.x_mean, units.y_mean)
    scale = np.append(units.x_scale, units.y_scale)
    outer = np.outer(scale, scale)
    joint = log_gain(scale)
    inputs = joint if antecedent == "paper" else log_gain(units.x_scale)
    with np.errstate(over="ignore", under="ignore"):
        mapped = model._replace(
            centers=shift + model.centers * scale,
            covariances=model.covariances * outer,
            norm_matrices=model.norm_matrices * (np.exp(joint) / outer),
            input_norms=model.input_norms * (np.exp(inputs) / outer[:-1, :-1]),
            softening=None
            if model.softening is None
            else model.softening * np.exp(inputs),
            lower_coef=coefficients_to_data_units(model.lower_coef, units),
            upper_coef=coefficients_to_data_units(model.upper_coef, units),
            band_coef=band_to_units(model.band_coef, units.y_scale**2, units.x_scale),
        )
    arrays = [np.asarray(v) for v in mapped if isinstance(v, np.ndarray)]
    if not all(np.all(np.isfinite(a)) for a in arrays):
        raise ValueError(
            "The fitted model does not fit in float64 in the units of the data "
            "(an overflow when mapping it back from standardised units); express "
            "X and y in other units."
        )
    return mapped


def to_standard_units(model, units):
    """The antecedents of a model in the data's units, on standardised data.

    The inverse map of :func:`to_data_units` for the centres, covariances and norms
    (with the marginal gain for the input norms and softenings, which leaves the
    memberships of Eq. (15) unchanged whatever norm the model uses); the
    coefficients are kept as they are.

    Parameters
    ----------
    model : Type2FuzzyModel
    units : DataUnits

    Returns
    -------
    model : Type2FuzzyModel
    """
    shift = np.append(units.x_mean, units.y_mean)
    scale = np.append(units.x_scale, units.y_scale)
    outer = np.outer(scale, scale)
    inputs = np.exp(-log_gain(units.x_scale))
    return model._replace(
        centers=(model.centers - shift) / scale,
        covariances=model.covariances / outer,
        norm_matrices=model.norm_matrices * (outer * np.exp(-log_gain(scale))),
        input_norms=model.input_norms * (outer[:-1, :-1] * inputs),
        softening=None if model.softening is None else model.softening * inputs,
        band_coef=band_to_units(
            model.band_coef, units.y_scale**-2.0, 1.0 / units.x_scale
        ),
    )


def band_to_units(band_coef, output_gain, input_scale):
    """Band coefficients ``[v_l, u_l]`` with the output variances ``v`` times
    ``output_gain`` and the input variances ``u_i`` times ``input_scale_i²``.

    A variance ``v + Σ_i u_i (∂w/∂z_i)²`` on ``z = (s - m) / σ_s`` and ``w = (ξ -
    m_ξ) / σ_ξ`` is ``σ_ξ² v + Σ_i u_i σ_s,i² (∂ξ/∂s_i)²`` in the data's units
    (``σ_ξ² (∂w/∂z_i)² = σ_s,i² (∂ξ/∂s_i)²``): ``output_gain = σ_ξ²``,
    ``input_scale = σ_s``. None stays None.
    """
    if band_coef is None:
        return None
    scaled = np.array(band_coef, dtype=np.float64)
    scaled[:, 0] *= output_gain
    scaled[:, 1:] *= np.asarray(input_scale) ** 2
    return scaled


def inputs_to_standard(model, x_mean, x_scale):
    """The same model on standardised inputs ``z = (s - x_mean) / x_scale``.

    Its reproduction at ``z`` equals the model's at ``s`` (outputs in the data's
    units): centres' inputs ``(c_s - m) / σ``, coefficients ``b_0 = a_0 + a_s · m``,
    ``b_i = a_i σ_i``, and input norms ``S Â S`` and softenings scaled by
    ``det(S)^(-2/I)``, which leaves the memberships of Eq. (15) unchanged and keeps
    the distances of order one. Derivatives in ``z`` are those in ``s`` times
    ``σ`` (:meth:`Type2FuzzyRegressor.predict_derivatives`).

    Parameters
    ----------
    model : Type2FuzzyModel
    x_mean, x_scale : ndarray of shape (n_inputs,)

    Returns
    -------
    model : Type2FuzzyModel
    """
    n_inputs = x_mean.size
    gain = np.exp(-log_gain(x_scale))
    centers = model.centers.copy()
    centers[:, :n_inputs] = (centers[:, :n_inputs] - x_mean) / x_scale
    return model._replace(
        centers=centers,
        input_norms=model.input_norms * (np.outer(x_scale, x_scale) * gain),
        softening=None if model.softening is None else model.softening * gain,
        **_standard_coefficients(model, x_mean, x_scale),
    )


def coefficients_to_standard(model, standard, x_mean, x_scale):
    """:func:`inputs_to_standard` of a model whose antecedents are those of a model
    already on standardised inputs: only the coefficients are transformed.

    Parameters
    ----------
    model : Type2FuzzyModel
        In the data's units.
    standard : Type2FuzzyModel
        A model with the same antecedents, on the standardised inputs (whose
        centres, input norms and softening are taken).
    x_mean, x_scale : ndarray of shape (n_inputs,)

    Returns
    -------
    model : Type2FuzzyModel
    """
    return model._replace(
        centers=standard.centers,
        input_norms=standard.input_norms,
        softening=standard.softening,
        **_standard_coefficients(model, x_mean, x_scale),
    )


def _standard_coefficients(model, x_mean, x_scale):
    """The coefficients and band of ``model`` on ``z = (s - x_mean) / x_scale``."""
    n_inputs = x_mean.size
    inverse = np.zeros((n_inputs + 1, n_inputs + 1))  # b = T⁻¹ a
    inverse[0, 0] = 1.0
    inverse[0, 1:] = x_mean
    inverse[1:, 1:] = np.diag(x_scale)
    return {
        "lower_coef": model.lower_coef @ inverse.T,
        "upper_coef": model.upper_coef @ inverse.T,
        "band_coef": band_to_units(model.band_coef, 1.0, 1.0 / x_scale),
    }
