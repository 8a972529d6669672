"""Exceptions raised by vibstab.

Every error that a user can cause with bad input is a :class:`VibstabError`;
the command-line interface turns them into one line on stderr and exit status 2.
"""

from __future__ import annotations


class VibstabError(ValueError):
    """Base class of the errors that bad input to vibstab raises."""


class ParameterError(VibstabError):
    """A parameter is outside its allowed range.

    Parameters
    ----------
    name : str
        The parameter's name, as the user wrote it.
    value : object
        The offending value.
    allowed : str
        The allowed range, in words (for example ``"a finite number > 0"``).
    reason : str, optional
        Why the range is what it is.
    """

    def __init__(self, name: str, value: object, allowed: str, reason: str = "") -> None:
        self.name = name
        self.value = value
        self.allowed = allowed
        self.reason = reason
        shown = value
        if type(value).__module__ == "numpy" and getattr(value, "ndim", None) == 0:
            shown = value.item()  # type: ignore[attr-defined]  # 'inf', not 'np.float64(inf)'
        message = f"{name} must be {allowed} (got {shown!r})"
        if reason:
            message += f": {reason}"
        super().__init__(message)


class MissingParameterError(ParameterError):
    """A required parameter is absent.

    Parameters
    ----------
    name : str
        The parameter's name, as the user wrote it.
    reason : str, optional
        When or why it is needed.

    Examples
    --------
    >>> str(MissingParameterError("alpha", "needed with highpass"))
    'alpha must be given: needed with highpass'
    """

    def __init__(self, name: str, reason: str = "") -> None:
        self.name = name
        self.value = None
        self.allowed = "given"
        self.reason = reason
        VibstabError.__init__(self, f"{name} must be given" + (f": {reason}" if reason else ""))


class UsageError(VibstabError):
    """Options or keys that cannot be used together, or are used in the wrong place.

    The message is the whole sentence, for example ``"--gain-si must be left out
    when --gain is given"``.
    """


class ModelError(VibstabError):
    """A model is well formed but outside what the analysis supports.

    For example an open loop with right-half-plane poles, for which the simple
    Nyquist argument used here does not hold.
    """


class CannotAssessError(VibstabError):
    """The data available do not decide the question.

    For example, a crossing may lie outside the frequency range of a measured response.
    """
