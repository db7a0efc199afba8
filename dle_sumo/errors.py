"""The one error type the command line prints as a single line.

Anything a user can get wrong (a file, a field, a value) is raised as a DLEError whose
message names the culprit; the CLI prints ``error: <message>`` and exits 2 instead of a
traceback from deep inside SUMO or numpy.
"""


class DLEError(Exception):
    """A user-facing error: its message is one line naming the file, field or value."""
