"""A base for the writers that own a file: context manager, closed when collected."""


class Closing:
    """Gives a class with an idempotent ``close()`` the ``with`` statement and a close when
    the object is collected (errors on that late close are ignored: the interpreter may be
    shutting down)."""

    def close(self) -> None:  # pragma: no cover - every subclass defines it
        raise NotImplementedError

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass
