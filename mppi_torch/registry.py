"""Leaf classes by config name, and the class a config's ``_target_`` names.

Samplers and optimizers are both small leaf classes of a base that registers each subclass with a
``name`` as it is defined, so `make_sampler("zoh", ...)` / `make_optimizer("cem", ...)` find it, while
a run's config names the class by module path (Hydra's ``_target_``), which needs no registry at all.
"""

from __future__ import annotations


class LeafRegistry:
    """The leaf classes of one base, by their config name.

    kind: what they are, for messages ('sampler'); base: the base class's path
    ('mppi_torch.samplers.Sampler'); example: a built-in class's path a message offers
    ('mppi_torch.samplers.CubicSplineSampler'); plugin: what a plug-in's path looks like
    ('their_pkg.module.StepSampler').
    """

    def __init__(self, kind: str, base: str, example: str, plugin: str) -> None:
        self.kind, self.base, self.example, self.plugin = kind, base, example, plugin
        self._classes: dict[str, type] = {}

    def register(self, cls: type) -> None:
        """Register a class by its name; a second class may not take a name already taken (the same
        class defined again, as a reloaded module does, replaces its old self)."""
        known = self._classes.get(cls.name)
        if known is not None and f"{known.__module__}.{known.__qualname__}" != f"{cls.__module__}.{cls.__qualname__}":
            raise ValueError(f"{self.kind} name {cls.name!r} of {cls.__module__}.{cls.__qualname__} is taken by "
                             f"{known.__module__}.{known.__qualname__}; give the class another name")
        self._classes[cls.name] = cls

    def known(self) -> dict[str, type]:
        """The classes defined so far, by config name."""
        return dict(self._classes)

    def resolve(self, target: str, base: type) -> type:
        """The class a config's ``_target_`` names (a module path, imported by Hydra's `get_class`) or
        a registered config name; ValueError in one line otherwise, or if it is no subclass of base."""
        if "." in target:
            import logging

            from hydra.utils import get_class

            # get_class logs a multi-line error of its own before it raises; the ValueError says it in one line
            hydra_log = logging.getLogger("hydra.utils")
            was_disabled, hydra_log.disabled = hydra_log.disabled, True
            try:
                cls = get_class(target)
            except Exception as err:  # ImportError, AttributeError, Hydra's wrapping of either
                raise ValueError(f"_target_={target!r} cannot be imported ({type(err).__name__}); a {self.kind} class "
                                 f"is named by its module path in an installed package, e.g. {self.example}") from None
            finally:
                hydra_log.disabled = was_disabled
        else:
            if target not in self._classes:
                raise ValueError(f"unknown {self.kind} {target!r}; choose one of {sorted(self._classes)}, or name a "
                                 f"plug-in by its class path ({self.plugin})")
            cls = self._classes[target]
        if not (isinstance(cls, type) and issubclass(cls, base)):
            raise ValueError(f"_target_={target!r} is not a subclass of {self.base}")
        return cls
