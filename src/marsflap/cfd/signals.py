"""SIGTERM and SIGINT as an exception in the main thread, so that a run can stop the tool it runs,
mark its case and unwind (:func:`signals_raise`)."""

import contextlib
import signal
import threading

class _Signalled(BaseException):
    """Raised in the main thread by the handler of :func:`signals_raise`."""

    def __init__(self, signum):
        super().__init__(signum)
        self.signum = signum


@contextlib.contextmanager
def signals_raise(on_signal=None):
    """Within the block, SIGTERM and SIGINT raise ``_Signalled(signum)`` after calling
    ``on_signal(signum)`` (which forwards the signal to a child); later signals during the
    cleanup are forwarded again but raise nothing.  Outside the main thread (where Python cannot
    install handlers) the block runs as is and relies on ``finally`` clean-up."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    got = []

    def handler(signum, frame):
        if on_signal is not None:
            on_signal(signum)
        if not got:
            got.append(signum)
            raise _Signalled(signum)

    previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield
    finally:
        for sig, h in previous.items():
            signal.signal(sig, h)
