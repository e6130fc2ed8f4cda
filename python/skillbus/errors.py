"""The errors of the skillbus client: every failure of a request is one of these."""


class SkillbusError(Exception):
    """Base class of the client's errors."""


class Timeout(SkillbusError):
    """Nothing answered before the timeout (the responder may be gone or slow)."""

    def __init__(self, key: str, seconds: float):
        super().__init__(f"{key}: no reply within {seconds:g} s")
        self.key, self.seconds = key, seconds


class NoResponder(SkillbusError):
    """No process serves this key (yet): the query was answered empty at once."""

    def __init__(self, key: str):
        super().__init__(f"{key}: nothing serves this key")
        self.key = key


class RemoteError(SkillbusError):
    """The responder refused the request, and said why (the same text a Rust client gets)."""

    def __init__(self, key: str, reason: str):
        super().__init__(f"{key}: {reason}")
        self.key, self.reason = key, reason


class DecodeError(SkillbusError):
    """A payload is not the message its encoding names."""

    def __init__(self, key: str, reason: str):
        super().__init__(f"{key}: {reason}")
        self.key, self.reason = key, reason
