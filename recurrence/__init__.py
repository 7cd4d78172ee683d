"""recurrence: exact recurrent-state analysis of the Chau–Xu–Liu tollbooth traffic model."""
from recurrence.model import EMPTY, ModelError, Ring, State, StepResult, format_state, parse_state, step
from recurrence.orbits import Orbit, analyze_orbit, brent, floyd, spacetime_diagram

__version__ = "0.1.0"
