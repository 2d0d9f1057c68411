"""The one exception type that the ``analyze`` command turns into a clean exit status 2."""


class AnalysisError(Exception):
    """Bad input (file, column, script, sizes); the message is meant for the user as it is."""
