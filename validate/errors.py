"""The one exception type that the diagnose tool turns into a clean exit status 2."""


class DiagnoseError(Exception):
    """Bad input (file, column, model, excitation); the message is one line for the user."""
