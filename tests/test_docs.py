"""Every public name (each module's ``__all__``) has a docstring, as the API site shows it."""

import importlib
import inspect
import pkgutil

import griffe
import pytest

import jacomp


def public_modules() -> list[str]:
    names = ["jacomp"]
    for info in pkgutil.walk_packages(jacomp.__path__, "jacomp."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            names.append(info.name)
    return names


PACKAGE = griffe.load("jacomp", search_paths=["src"], resolve_aliases=False)


def documented(name: str, member: str) -> bool:
    """The static docstring, as mkdocstrings renders it (griffe: a method that overrides a
    documented one shows no docstring unless it has its own)."""
    obj = PACKAGE[f"{name}.{member}".removeprefix("jacomp.")]
    while obj.is_alias:
        obj = obj.final_target
    return obj.docstring is not None and bool(obj.docstring.value.strip())


@pytest.mark.parametrize("name", public_modules())
def test_every_public_name_has_a_docstring(name):
    module = importlib.import_module(name)
    assert module.__doc__, f"{name} has no module docstring"
    missing = []
    for symbol in getattr(module, "__all__", ()):
        if not documented(name, symbol):
            missing.append(symbol)
            continue
        obj = getattr(module, symbol)
        if not inspect.isclass(obj) or not obj.__module__.startswith("jacomp"):
            continue
        for attribute, value in vars(obj).items():
            if isinstance(value, (staticmethod, classmethod)):
                value = value.__func__
            if attribute.startswith("_") or not (inspect.isfunction(value) or isinstance(value, property)):
                continue
            if not documented(name, f"{symbol}.{attribute}"):
                missing.append(f"{symbol}.{attribute}")
    assert not missing, f"{name}: no docstring for {', '.join(missing)}"
