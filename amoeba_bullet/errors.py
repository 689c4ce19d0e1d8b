"""Errors a user can cause, reported as one line by the CLI (exit code 2)."""


class UserInputError(ValueError):
    """A value given by the user (file, parameter, name, pose) is not acceptable.

    The message is one sentence that names the bad value and says what was expected.
    """
