"""The one exception type for bad input to the tools, which ``analyze`` and ``diagnose``
turn into one line on stderr and exit status 2 (analysis/command.py)."""


class InputError(Exception):
    """Bad input (file, column, script, model, sizes, excitation); the message is one line
    meant for the user as it is."""


#: The names analysis/ and validate/ used before they shared one error type.
AnalysisError = InputError
DiagnoseError = InputError
