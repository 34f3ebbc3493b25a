"""PyTorch architectures, their registry and the physics losses (DESIGN.md §5–6)."""

# Imported in the order the registry lists them: lstm, gru, cnn, convlstm, tcn, transformer.
from models import recurrent  # noqa: I001, F401
from models import cnn, convlstm, tcn, transformer  # noqa: F401
from models.registry import architectures, build_model, count_parameters

__all__ = ["architectures", "build_model", "count_parameters"]
