"""The controller protocol and the shared evaluation constants.

A controller is a :class:`ControllerLaw`, the one interface the evaluation
(:mod:`gncbench.flutter.evaluation.evaluate`), the closed-loop boundary
(:mod:`gncbench.flutter.evaluation.closed_loop_boundary`), the robustness study and the CLI use. A
linear
law gives ``linear_at`` (the controller used at a flight condition). A nonlinear one (the fuzzy
gain-scheduled controller, :mod:`gncbench.flutter.evaluation.fuzzy_sweep`) gives
``frozen_at`` (the frozen-gain linear controllers over its gain range: stability and the
largest real part are taken over all of them) and ``simulate_initial`` /
``simulate_turbulence`` (its own nonlinear simulations returning the same signals). A builder
turns :class:`BuildOptions` into a law; the builders are registered by name in
:data:`gncbench.flutter.evaluation.registry.CONTROLLER_BUILDERS`.

The data types exchanged between the controllers and the evaluation are defined here too, below
both: :class:`LinearController` (a linear compensator ``u = K(s) y``) and :class:`LqgWeights`
(the weights of an LQG design; :mod:`gncbench.flutter.controllers.lqg` re-exports both).

The constants fix the experiments every law is judged by (the 1 deg initial pitch disturbance
and its record, the seeded turbulence realisation), so a controller that runs its own
simulations uses the same ones. Controllers import this module, never the evaluation.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from gncbench.errors import InputError
from gncbench.flutter._control import python_control
from gncbench.flutter.analysis.simulate import InitialResponse
from gncbench.flutter.model.plant import plant as _plant

if TYPE_CHECKING:  # annotations only: python-control imports matplotlib, and the controllers
    # import this module (the protocol sits below them)
    import control


__all__ = [
    "INITIAL_PITCH_DEG",
    "INITIAL_RESPONSE_DT",
    "INITIAL_RESPONSE_SECONDS",
    "TURBULENCE_SEED",
    "TURBULENCE_SIM_DT",
    "TURBULENCE_SIM_SECONDS",
    "BuildOptions",
    "ControllerLaw",
    "LinearController",
    "LqgWeights",
    "PlantFn",
    "condition_key",
    "default_plant_fn",
    "siso",
]

INITIAL_PITCH_DEG: float = 1.0
"""Initial pitch disturbance of the note's Fig. 2 (deg)."""
INITIAL_RESPONSE_SECONDS: float = 2.0
"""Record length of the initial-disturbance response (s): about 9 flutter periods."""
INITIAL_RESPONSE_DT: float = 1e-3
"""Sampling interval of the initial-disturbance response (s)."""
TURBULENCE_SIM_SECONDS: float = 10.0
"""Length of the seeded turbulence realisation used for the peak values (s)."""
TURBULENCE_SIM_DT: float = 2e-3
"""Sampling interval of the seeded turbulence realisation (s)."""
TURBULENCE_SEED: int = 20260
"""Seed of the turbulence realisation (fixed: results are reproducible)."""

PlantFn = Callable[..., Any]
"""Plant factory: ``(condition, *, outputs, gust) -> control.StateSpace``
(:func:`gncbench.flutter.model.plant.plant`)."""


@dataclass(frozen=True)
class LqgWeights:
    """Weights and noise intensities of an LQG design (on the plant's SI states).

    Attributes
    ----------
    q : ndarray, shape (n, n)
        State weight of the regulator, symmetric positive semidefinite.
    r : ndarray, shape (m, m)
        Control weight (u in rad), symmetric positive definite.
    xi : ndarray, shape (n, n)
        Process-noise intensity, noise entering every state (``G = I``), symmetric PSD.
    theta : ndarray, shape (p, p)
        Measurement-noise intensity (accelerometer, (m/s^2)^2 s), symmetric positive definite.
    """

    q: np.ndarray
    r: np.ndarray
    xi: np.ndarray
    theta: np.ndarray


@dataclass(frozen=True)
class LinearController:
    """A linear output-feedback controller ``u = K(s) y`` (positive sign convention).

    Attributes
    ----------
    name : str
        Short name ("lqg", "reduced-6", ...).
    system : control.StateSpace
        Controller from the measurement ``y`` (accelerometer, m/s^2) to the commanded
        deflection ``u`` (rad). The plant-input loop transfer function is ``-K(s) P(s)``.
    design_point : tuple of float or None
        ``(mach, q_psf)`` the controller was designed at.
    diagnostics : dict
        Design diagnostics (Riccati residuals, Hankel singular values, ...).
    """

    name: str
    system: control.StateSpace
    design_point: tuple[float, float] | None = None
    diagnostics: dict[str, Any] = field(default_factory=dict)

    @property
    def order(self) -> int:
        """Number of controller states."""
        return int(self.system.nstates)


@dataclass(frozen=True)
class ControllerLaw:
    """A controller as the evaluation sees it.

    Attributes
    ----------
    name : str
    order : int
        Number of controller states.
    linear_at : callable or None
        ``linear_at(condition, plant) -> StateSpace | None``: the linear controller used at a
        condition (``plant`` is the SISO plant there, for laws designed per point); ``None``
        result = open loop.
    frozen_at : callable or None
        For a nonlinear law: ``frozen_at(condition, plant) -> list of StateSpace``, the
        frozen-gain linear controllers spanning its gain range.
    simulate_initial : callable or None
        For a nonlinear law: ``simulate_initial(condition, plant_with_gust, theta0_rad,
        t_final_s, dt_s) -> InitialResponse`` with the signals of
        :data:`gncbench.flutter.analysis.simulate.RESPONSE_SIGNALS`.
    simulate_turbulence : callable or None
        For a nonlinear law: ``simulate_turbulence(condition, plant_with_gust, gust) ->
        (rms_si, peak_si)``, 5 values each.
    controller : LinearController or None
        The fixed linear controller, if there is one (for export).
    diagnostics : dict
    """

    name: str
    order: int
    linear_at: Callable[[Any, control.StateSpace], control.StateSpace | None] | None = None
    frozen_at: Callable[[Any, control.StateSpace], list[control.StateSpace]] | None = None
    simulate_initial: Callable[..., InitialResponse] | None = None
    simulate_turbulence: Callable[..., tuple[Sequence[float], Sequence[float]]] | None = None
    controller: LinearController | None = None
    diagnostics: dict[str, Any] = field(default_factory=dict)

    def systems_at(self, condition: Any, plant: control.StateSpace
                   ) -> list[control.StateSpace | None]:
        """The linear system(s) whose closed loops decide stability at ``condition``.

        Parameters
        ----------
        condition : FlightCondition
            The flight condition (Mach number, dynamic pressure in psf).
        plant : control.StateSpace
            The SISO plant at ``condition``: input ``delta_cmd`` (rad), output the
            accelerometer (m/s^2).

        Returns
        -------
        list of control.StateSpace or None
            One controller (``linear_at``: input the measurement, output ``delta_cmd`` (rad)), or
            the frozen-gain controllers (``frozen_at``); None stands for the open loop.
        """
        if self.frozen_at is not None:
            return list(self.frozen_at(condition, plant))
        if self.linear_at is None:
            raise InputError("law", self.name, "a law with linear_at or frozen_at")
        return [self.linear_at(condition, plant)]


@dataclass(frozen=True)
class BuildOptions:
    """What a controller builder needs.

    Attributes
    ----------
    plant_fn : callable
        ``plant_fn(condition, outputs=("accel",), gust=False) -> StateSpace``.
    design_condition : object
        The maximum dynamic pressure design point.
    order : int or None
        Requested order (reduced controller only).
    weights : LqgWeights or None
        LQG weights (default the note's Eq. 8 read on ft and rad,
        :func:`~gncbench.flutter.controllers.lqg.nominal_note_weights`).
    fcl : FuzzySystem, path or None
        Kfuzz system of the fuzzy controller (default the shipped one).
    """

    plant_fn: PlantFn
    design_condition: Any
    order: int | None = None
    weights: LqgWeights | None = None
    fcl: Any = None


def default_plant_fn() -> PlantFn:
    """The plant factory used by default: :func:`gncbench.flutter.model.plant.plant`.

    Returns
    -------
    callable
        :func:`gncbench.flutter.model.plant.plant`.
    """
    return _plant


def condition_key(condition: Any) -> tuple[float, float]:
    """``(mach, q_psf)`` of a flight condition, the key of per-point results and plants.

    Parameters
    ----------
    condition : FlightCondition
        The flight condition (Mach number, dynamic pressure in psf).

    Returns
    -------
    tuple of float
        ``(mach, q_psf)`` (-, psf).
    """
    return (float(condition.mach), float(condition.q_psf))


def siso(plant: control.StateSpace) -> control.StateSpace:
    """The ``delta_cmd -> measurement`` channel, keeping the state names.

    Parameters
    ----------
    plant : control.StateSpace
        Plant whose first input is ``delta_cmd`` (rad) and first output the measurement.

    Returns
    -------
    control.StateSpace
        The single-input single-output plant ``delta_cmd`` (rad) -> first output, with the
        plant's states.
    """
    control = python_control()
    return control.ss(plant.A, np.asarray(plant.B)[:, :1], np.asarray(plant.C)[:1, :],
                      np.asarray(plant.D)[:1, :1], states=list(plant.state_labels),
                      inputs=["delta_cmd"], outputs=[plant.output_labels[0]])
