"""Commands: one behavior instance, what staff issue and what a policy outputs."""

from pydantic import Field

from facilitator.models.base import FrozenModel


class Command(FrozenModel):
    """Perform ``behavior``, aimed at user ``target`` (a user id) when the behavior takes one."""

    behavior: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    target: str | None = None

    def __str__(self) -> str:
        return self.behavior if self.target is None else f"{self.behavior} → {self.target}"
