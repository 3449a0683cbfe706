"""The one base class of sphsim's errors, so a caller can catch everything sphsim refuses.

Every error the library raises on purpose (a bad scene, a damaged snapshot, a run that cannot go
on, an output folder that holds a run) is a SphsimError; each keeps its older base class too
(ValueError, RuntimeError) so code that caught those still does.
"""


class SphsimError(Exception):
    """Something sphsim refuses or cannot do; the message is one line naming what is wrong."""
