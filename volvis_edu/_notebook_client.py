"""nbclient's ``NotebookClient`` polling the kernel in short slices (the site, the notebook
tests and ``benchmarks.lesson_times`` execute notebooks with it).

Rarely the kernel's reply to a cell with ipywidgets sits in the socket while the client keeps
waiting (nbclient issue 312: kernel idle, client idle in its event loop): one long ``poll`` on
the ZMQ socket misses the wake-up. A new ``poll`` checks the socket's events first, so asking
again every couple of seconds picks such a message up.
"""

from __future__ import annotations

from queue import Empty
from time import monotonic

POLL_SLICE = 2.0  # seconds


def _poll_in_slices(channel) -> None:
    get_msg = channel.get_msg

    async def sliced_get_msg(timeout=None):
        deadline = None if timeout is None else monotonic() + timeout
        while True:
            left = POLL_SLICE if deadline is None else max(0.0, min(POLL_SLICE, deadline - monotonic()))
            try:
                return await get_msg(timeout=left)
            except Empty:
                if deadline is not None and monotonic() >= deadline:
                    raise

    channel.get_msg = sliced_get_msg


def sliced_polling_client():
    """The client class; built on first use, since importing nbclient (and nbformat's schema
    validator) costs seconds that importing the library or collecting the fast lane should not pay."""
    from nbclient import NotebookClient

    class SlicedPollingClient(NotebookClient):
        async def async_start_new_kernel_client(self):
            kc = await super().async_start_new_kernel_client()
            _poll_in_slices(kc.shell_channel)
            _poll_in_slices(kc.iopub_channel)
            return kc

    return SlicedPollingClient
