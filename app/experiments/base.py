"""What an experiment type is: the plug-in unit of a lesson.

The page, `armlab run`, the lessons' checks and the tests reach an experiment only through this
protocol, so the same numbers appear everywhere. A type declares

- `params`: the names, units and ranges that sliders and `--set` accept (app.params.ParamSpec);
- `controllers`, `references`, `choices`: the words a lesson's scenario may use;
- `from_lesson(lesson, values)`: the request of a lesson at slider values (ParamError if refused);
- `analyse(request)`: resolve every default and run the linear analysis where a linear model
  describes the loop that runs (an analysis object with `.exp`, the resolved request);
- `run_job(request, extra)`: one simulation of the full nonlinear robot, a plain function of
  picklable arguments (the page's worker processes run it), and `simulation(analysis, raw)`: its
  result as the page draws it (`.t`, `.q`, `.metrics`), called as `simulation(analysis, *raw)`;
- `quantities`: the named numbers of an analysis and its simulation (exercise checks, readouts);
- `values_of(analysis)`: the slider-nameable values an analysis ran with (every default filled);
- `cli`: `armlab run NAME`'s options (`add_arguments(parser)`), the run (`run(args)` → the JSON
  object) and the lines printed without --json (`summary(out)`).

The variants a view overlays are requests of the same type with some fields changed; the page
batches them with its own run (app.page.variants).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from app.params import ParamSpec


@dataclass(frozen=True)
class Quantity:
    """A named number of an experiment: label and unit for people, kind "linear" (known from
    the linear analysis at once) or "sim" (from the simulation), and how to get it (None where
    it is not defined, e.g. the overshoot of an unstable run)."""

    name: str
    label: str
    unit: str
    kind: str
    get: Callable[[Any, Any], float | None]
    undefined: str = ""              # what None means here, said where "—" would be (e.g. "no table: N = 0")


@dataclass(frozen=True)
class ExperimentType:
    """One experiment type: what it accepts and the functions that compute it (see above)."""

    name: str
    request_type: type
    params: Mapping[str, ParamSpec]
    controllers: tuple[str, ...]
    references: tuple[str, ...]
    choices: Mapping[str, tuple[str, ...]]    # text-valued fields a lesson may offer as a dropdown
    quantities: Mapping[str, Quantity]
    from_lesson: Callable[[Any, dict[str, float]], Any]
    analyse: Callable[[Any], Any]
    run_job: Callable[..., tuple]              # (request, extra=None) → raw, picklable
    simulation: Callable[..., Any]             # (analysis, *raw) → the run as the page draws it
    values_of: Callable[[Any], dict[str, float]]
    cli: Any                                   # module: HELP, add_arguments, run, summary
    choice_labels: Mapping[str, Mapping[str, str]] = field(default_factory=dict)   # option → what a dropdown shows
