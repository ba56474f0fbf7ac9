"""The base class every data model derives from: frozen, strict about unknown fields."""

from pydantic import BaseModel, ConfigDict


class FrozenModel(BaseModel):
    """An immutable pydantic model that rejects fields it does not declare."""

    model_config = ConfigDict(frozen=True, extra="forbid")
