"""Joint controllers behind one interface (base.Controller), their design and their forms."""
from .base import Controller
from .factory import make_controller
from .feedforward import GravityFeedforward
from .pd import P, PD, PDTacho
from .pid import PID
from .pid_forms import PIDParallel, PIDSeries, PIDStandard, symmetric_optimum
from .state_feedback import ObserverBasedFeedback, StateFeedback
from .state_space import (Observer, design_observer, joint_state_space, joint_state_space_with_current,
                          lqr_gains, place_gains, reference_gain)

__all__ = [
    "Controller", "make_controller", "GravityFeedforward", "P", "PD", "PDTacho", "PID",
    "PIDParallel", "PIDSeries", "PIDStandard", "symmetric_optimum", "ObserverBasedFeedback",
    "StateFeedback", "Observer", "design_observer", "joint_state_space",
    "joint_state_space_with_current", "lqr_gains", "place_gains", "reference_gain",
]
