"""Identification of a primitive's convergence (M, α, ε) and safe RoA S from closed-loop runs.

Robot-agnostic: it imports no simulator. A robot package supplies a system factory (see
:mod:`mp_ompl.identify.system`): the primitive, a sampler of (x0, ξ, t0), a rollout that
returns the closed-loop trajectory and a safe flag, and a feature map. The campaign engine
(:mod:`mp_ompl.campaign`) runs the samples; :func:`fit_roa` turns its table into an
:class:`IdentifiedRoa`, a versioned data file that builds the primitive's StateSet and
ExponentialConvergence.

Names are exported lazily: importing the package (as the A1 primitives do to read their
data files) does not load pandas, Dask or matplotlib until a name that needs them is used.
"""

from __future__ import annotations

import importlib

_LAZY: dict[str, str] = {
    "BinomialEstimate": "mp_ompl.identify.binomial",
    "ClosedLoopRun": "mp_ompl.identify.system",
    "CoordinateFeatures": "mp_ompl.identify.features",
    "Envelope": "mp_ompl.identify.envelope",
    "FORMAT": "mp_ompl.identify.result",
    "FORMAT_VERSION": "mp_ompl.identify.result",
    "FeatureMap": "mp_ompl.identify.features",
    "FeatureRegion": "mp_ompl.identify.region",
    "FitConfig": "mp_ompl.identify.estimate",
    "FlooredExponentialConvergence": "mp_ompl.identify.envelope",
    "FunctionFeatures": "mp_ompl.identify.features",
    "IdentificationSystem": "mp_ompl.identify.system",
    "IdentifiedRoa": "mp_ompl.identify.result",
    "RegionUnion": "mp_ompl.identify.region",
    "RunLabels": "mp_ompl.identify.labels",
    "StartSample": "mp_ompl.identify.system",
    "Trace": "mp_ompl.identify.envelope",
    "Validation": "mp_ompl.identify.estimate",
    "build_system": "mp_ompl.identify.system",
    "certify_scale": "mp_ompl.identify.region",
    "choose_epsilon": "mp_ompl.identify.envelope",
    "clopper_pearson_bounds": "mp_ompl.identify.binomial",
    "code_version": "mp_ompl.provenance",
    "dt_min_s": "mp_ompl.identify.envelope",
    "estimate_roa": "mp_ompl.identify.estimate",
    "fit_envelope": "mp_ompl.identify.envelope",
    "fit_roa": "mp_ompl.identify.estimate",
    "grow_region": "mp_ompl.identify.region",
    "identification_trial": "mp_ompl.identify.system",
    "label_runs": "mp_ompl.identify.labels",
    "normal_quantile": "mp_ompl.identify.binomial",
    "run_identification_campaign": "mp_ompl.identify.estimate",
    "settled_errors": "mp_ompl.identify.envelope",
    "tracking_errors": "mp_ompl.identify.system",
    "validate_roa": "mp_ompl.identify.estimate",
    "validate_table": "mp_ompl.identify.estimate",
    "wilson_bounds": "mp_ompl.identify.binomial",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> object:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'mp_ompl.identify' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
