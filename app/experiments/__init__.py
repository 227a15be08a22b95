"""Experiments, the unit of a lesson: one package or module per experiment type behind the
protocol of app.experiments.base; app.experiments.registry finds them by name."""
