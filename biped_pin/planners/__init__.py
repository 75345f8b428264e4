"""Pure-numerics gait planners, chapter 3 of the thesis (numpy/scipy only; never imports biped_pin)."""

from biped_pin.errors import BipedError, InvalidDesign, UnreachableStep
from biped_pin.planners.cog_plan import THESIS_X0, THESIS_XF, CogPlan, plan_cog_x
from biped_pin.planners.design import THESIS_OBSERVER_POLES, THESIS_POLES, observer_gains, state_feedback_gains
from biped_pin.planners.gait import FOOT_LENGTH, FOOT_WIDTH, Gait, StepReferences, step_references
from biped_pin.planners.lipm import SpringFootPendulum, controllability_matrix, observability_matrix
from biped_pin.planners.trajectories import line, parabola_coefficients, quintic_blend, swing_height

__all__ = [
    "FOOT_LENGTH",
    "FOOT_WIDTH",
    "THESIS_OBSERVER_POLES",
    "THESIS_POLES",
    "THESIS_X0",
    "THESIS_XF",
    "BipedError",
    "CogPlan",
    "Gait",
    "InvalidDesign",
    "SpringFootPendulum",
    "StepReferences",
    "UnreachableStep",
    "controllability_matrix",
    "line",
    "observability_matrix",
    "observer_gains",
    "parabola_coefficients",
    "plan_cog_x",
    "quintic_blend",
    "state_feedback_gains",
    "step_references",
    "swing_height",
]
