"""adaptive_hinf: robust adaptive tracking control of uncertain control-affine
systems as python-control blocks.

Implements Koofgar, Hosseinnia and Sheikholeslam, "Robust adaptive nonlinear
control for uncertain control-affine systems and its applications"
(Springer): plants ``y^(n) = f(X,t) + g(X,t) u + d``, the adaptive
H-infinity controller of Theorem 1, the adaptive controller of Theorem 2,
their adaptation laws, gain design, and the paper's two examples.
"""

import inspect as _inspect

# adaptive_hinf.comparison registers its scenario family with adaptive_hinf.sweep when
# it is imported (here)
from . import (
    assistant,
    baselines,
    bounds,
    certificates,
    comparison,
    config,
    design,
    export,
    gallery,
    interactive,
    observers,
    paper,
    plants,
    plotting,
    scenario,
    sweep,
)
from ._errors import DesignHintWarning, SimulationError
from ._symbolic import state_symbols
from ._version import __version__
from .actuators import noisy_sensor, rate_limiter, saturation, sinusoidal_noise
from .adaptation import adaptation_law
from .bounds import UncertaintyBounds
from .closed_loop import closed_loop, initial_state
from .controllers import Smoothing, TrackingController, adaptive_controller, hinf_controller
from .models import (
    FAMILIES,
    Parameter,
    PlantFamily,
    TimeLaw,
    register_family,
    sinusoid_law,
    unregister_family,
)
from .plants import *  # noqa: F403  (the top-level names of the plant library: below)
from .references import drive_reference, function_reference, genesio_tesi_drive, sinusoid_reference
from .sampled import (
    sampled_adaptation_law,
    sampled_closed_loop,
    sampled_controller,
    sampled_observer,
    sampled_plant,
)
from .signals import (
    chirp_disturbance,
    function_disturbance,
    random_disturbance,
    sinusoid_disturbance,
    zero_disturbance,
)
from .simulate import simulate, tracking_error, tracking_metrics

__all__ = [
    "__version__", "citation", "certificates", "config", "design", "paper", "scenario",
    "plotting", "sweep", "export", "assistant", "interactive",
    "SimulationError", "DesignHintWarning", "gallery", "UncertaintyBounds",
    "sinusoid_reference", "function_reference", "drive_reference", "genesio_tesi_drive",
    "sinusoid_disturbance", "function_disturbance", "zero_disturbance",
    "hinf_controller", "adaptive_controller", "TrackingController", "Smoothing",
    "adaptation_law", "saturation", "noisy_sensor", "sinusoidal_noise",
    "closed_loop", "initial_state", "sampled_closed_loop", "sampled_controller",
    "sampled_adaptation_law", "sampled_plant", "sampled_observer",
    "simulate", "tracking_error", "tracking_metrics",
    "observers", "rate_limiter",
    # baselines, their comparison and non-periodic disturbances
    "baselines", "comparison", "random_disturbance", "chirp_disturbance",
    # one model, written once
    "PlantFamily", "Parameter", "TimeLaw", "sinusoid_law", "FAMILIES", "register_family",
    "unregister_family", "state_symbols",
]

# The plant library (plants.py, the gallery's tasks are in adaptive_hinf.gallery): each
# class and function of its __all__ is a top-level name too (ah.ControlAffinePlant,
# ah.van_der_pol, ah.van_der_pol_bounds, ah.van_der_pol_mu, ah.gyro_h), so that a new
# plant needs no edit here; its data (the families, the laws: ah.plants.VAN_DER_POL)
# are reached through ah.plants only.
for _name in plants.__all__:
    _obj = getattr(plants, _name)
    if _inspect.isclass(_obj) or _inspect.isfunction(_obj):
        __all__.append(_name)
    else:
        del globals()[_name]
del _name, _obj

_CITATION = """\
@article{koofgar_robust_adaptive,
  author    = {Koofgar, Hamid R. and Hosseinnia, Saeed and Sheikholeslam, Farid},
  title     = {Robust adaptive nonlinear control for uncertain control-affine
               systems and its applications},
  publisher = {Springer Science+Business Media B.V.},
  year      = {2008}
}"""


def citation() -> str:
    """BibTeX entry of the paper this toolbox implements (see also CITATION.cff).

    Returns
    -------
    str
        The entry, ``@article{...}``, for the paper of Koofgar, Hosseinnia and
        Sheikholeslam.

    See Also
    --------
    adaptive_hinf.paper.scenario : The paper's scenarios, reproduced.

    Examples
    --------
    >>> import adaptive_hinf as ah
    >>> "Koofgar" in ah.citation()
    True
    """
    return _CITATION


from . import _derive, _pickling  # noqa: E402

# bounds derived from a model build on the bounds module (RIGOR, the audit), and are
# offered in it (bounds.py does not import them)
for _name in ("derive", "DerivedBounds", "DerivationStep"):
    setattr(bounds, _name, getattr(_derive, _name))
bounds.__all__ += ["derive", "DerivedBounds", "DerivationStep"]
del _name

# the assistant builds on the design functions; its two entry points are offered
# under ah.design too, where a designer looks for them (design.py does not import it)
design.autodesign = assistant.autodesign            # type: ignore[attr-defined]
design.design_report = assistant.design_report      # type: ignore[attr-defined]

_pickling.register_all()   # the pickle reducers of the system classes above
