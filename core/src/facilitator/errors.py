"""Errors a person can act on: each says what went wrong, where, and what to do."""


class FacilitatorError(Exception):
    """A problem with input or set-up, reported as one line and exit code 2 by the CLI."""


class UnknownActivityError(FacilitatorError):
    """No installed plugin supplies the named activity."""


class DataFileError(FacilitatorError):
    """A trajectory or policy file is missing, malformed, or made for something else."""
