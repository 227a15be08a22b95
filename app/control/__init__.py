"""Joint controllers behind one interface (base.Controller), their design and their forms."""
from .base import Controller, SampleController
from .computed_torque import ComputedTorque, Feedforward
from .factory import make_controller
from .feedforward import GravityFeedforward
from .inverse_dynamics import GravityOnly, LookupTable, NewtonEuler
from .pd import P, PD, PDTacho
from .pid import PID
from .pid_forms import PIDParallel, PIDSeries, PIDStandard, symmetric_optimum
from .state_feedback import ObserverBasedFeedback, StateFeedback
from .state_space import (Observer, design_observer, joint_state_space, joint_state_space_with_current,
                          lqr_gains, place_gains, reference_gain)
from .timing import TimedLaw

__all__ = [
    "Controller", "SampleController", "Feedforward", "ComputedTorque", "NewtonEuler", "LookupTable",
    "GravityOnly", "TimedLaw", "make_controller", "GravityFeedforward", "P", "PD", "PDTacho", "PID",
    "PIDParallel", "PIDSeries", "PIDStandard", "symmetric_optimum", "ObserverBasedFeedback",
    "StateFeedback", "Observer", "design_observer", "joint_state_space",
    "joint_state_space_with_current", "lqr_gains", "place_gains", "reference_gain",
]
