"""PyTorch architectures, their registry and the physics losses (DESIGN.md §5–6).

`models.geodesy` needs no torch: importing it (or this package) does not load the architectures;
the first use of `architectures`, `build_model` or `count_parameters` does. `ARCHITECTURE_NAMES`
is the registry's names without torch, for checking a config (a test holds it to the registry).
"""

from typing import Any

__all__ = ["architectures", "build_model", "count_parameters"]
ARCHITECTURE_NAMES = ("lstm", "gru", "cnn", "convlstm", "tcn", "transformer")


def __getattr__(name: str) -> Any:
    """Register the architectures, in the order the registry lists them, on first use."""
    if name not in __all__:
        raise AttributeError(f"module 'models' has no attribute {name!r}")
    from models import recurrent  # noqa: I001, F401
    from models import cnn, convlstm, tcn, transformer  # noqa: F401
    from models import registry

    return getattr(registry, name)
