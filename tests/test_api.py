import importlib
import inspect

import pytest

import jacomp

MODULES = [
    "jacomp",
    "jacomp.errors",
    "jacomp.inverses",
    "jacomp.compensator",
    "jacomp.stack",
    "jacomp.state",
    "jacomp.tasks",
    "jacomp.models",
    "jacomp.sim",
    "jacomp.experiments.scara",
    "jacomp.experiments.demo",
    "jacomp.damping",
    "jacomp.limiter",
    "jacomp.support",
    "jacomp.models.robot",
    "jacomp.models.description",
    "jacomp.sim.plant",
    "jacomp.sim.loop",
    "jacomp.sim.playback",
    "jacomp.sim.render",
    "jacomp.trajectory.model",
    "jacomp.trajectory.files",
    "jacomp.trajectory.footsteps",
    "jacomp.trajectory.preview",
    "jacomp.trajectory.ik",
    "jacomp.trajectory.gait",
    "jacomp.trajectory.check",
    "jacomp.trajectory.zmp",
    "jacomp.trajectory.dynamics_filter",
    "jacomp.walking",
    "jacomp.walking.plan",
    "jacomp.walking.estimator",
    "jacomp.walking.feedback",
    "jacomp.walking.compensator",
    "jacomp.walking.stepping",
    "jacomp.walking.safety",
    "jacomp.walking.applications",
    "jacomp.walking.landing",
    "jacomp.sim.pd",
    "jacomp.models.packages",
    "jacomp.limits",
    "jacomp.atomic",
    "jacomp.sim.sensors",
    "jacomp.sim.disturbances",
    "jacomp.trajectory.database",
    "jacomp.trajectory.figures",
    "jacomp.analysis.conditioning",
    "jacomp.analysis.jacobians",
    "jacomp.analysis.trajectory_analysis",
    "jacomp.analysis.lyapunov",
    "jacomp.analysis.stability",
    "jacomp.analysis.report",
    "jacomp.trials",
    "jacomp.trials.campaign",
    "jacomp.trials.config",
    "jacomp.trials.distributions",
    "jacomp.trials.levels",
    "jacomp.trials.execution",
    "jacomp.trials.results",
    "jacomp.trials.runner",
    "jacomp.trials.margins",
    "jacomp.trials.statistics",
    "jacomp.trials.summary",
    "jacomp.trials.figures",
    "jacomp.trials.report",
    "jacomp.trials.progress",
]


@pytest.mark.parametrize("name", MODULES)
def test_all_lists_existing_public_names(name):
    module = importlib.import_module(name)
    assert len(module.__all__) == len(set(module.__all__))
    for symbol in module.__all__:
        assert hasattr(module, symbol), f"{name}.__all__ names missing {symbol}"
        assert not symbol.startswith("_")


def test_every_error_class_is_exported_and_in_the_tree():
    from jacomp import errors

    classes = [c for _, c in inspect.getmembers(errors, inspect.isclass) if issubclass(c, jacomp.JacompError)]
    assert len(classes) >= 9
    for cls in classes:
        assert cls.__name__ in jacomp.__all__
        assert issubclass(cls, jacomp.JacompError)


def test_the_package_is_marked_typed():
    from importlib import resources

    assert resources.files("jacomp").joinpath("py.typed").is_file()
