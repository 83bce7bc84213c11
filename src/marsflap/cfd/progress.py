"""Progress of one run for people (:class:`Progress`): the tool running, the periods simulated and
the time left."""

import sys
import time
from pathlib import Path

from marsflap.cfd.openfoam_env import MESH_TOOLS
from marsflap.cfd.tool_runs import _TIME

class Progress:
    """Progress of one run for people: the tool running and, while pimpleFoam runs, the periods
    simulated and the estimated time left.  On a terminal a tqdm bar (``stream.isatty()``);
    otherwise one plain line per tool and per simulated period, so that logs and pipes get it too.
    """

    def __init__(self, case_dir, period, n_periods, stream=None, bar=None):
        self.case = Path(case_dir).name
        self.period = float(period)
        self.n_periods = int(n_periods)
        self.stream = stream if stream is not None else sys.stderr
        self.use_bar = self.stream.isatty() if bar is None else bar
        self.t0 = time.monotonic()
        self.solve_t0 = None
        self.t_start = 0.0
        self.done_periods = 0
        self._bar = None
        self._solving = False

    def _line(self, text):
        print(f"[{self.case}] {text}", file=self.stream, flush=True)

    def tool(self, name, log_name):
        self._solving = name == "pimpleFoam"
        if self._solving:
            self.solve_t0 = time.monotonic()
            if self.use_bar and self._bar is None:
                from tqdm.auto import tqdm
                self._bar = tqdm(total=self.n_periods, desc=f"{self.case} pimpleFoam",
                                 unit="period", file=self.stream, smoothing=0.0,
                                 bar_format="{l_bar}{bar}| {n:.2f}/{total} periods "
                                            "[{elapsed}<{remaining}]")
                self._bar.update(self.done_periods)
            elif not self.use_bar:
                self._line(f"solving: pimpleFoam, periods {self.done_periods}/{self.n_periods} "
                           f"done ({log_name})")
        elif not self.use_bar or self._bar is None:
            self._line(f"{'meshing' if name in MESH_TOOLS else 'running'}: {name} ({log_name})")

    def extend(self, n_periods):
        """The run goes on to ``n_periods`` (an extended run)."""
        self.n_periods = int(n_periods)
        self.t_start = self.done_periods * self.period
        if self._bar is not None:
            self._bar.total = self.n_periods
            self._bar.refresh()

    def log_text(self, text):
        if not self._solving:
            return
        times = _TIME.findall(text)
        if not times:
            return
        try:
            t = float(times[-1])
        except ValueError:
            return
        periods = t / self.period
        if self._bar is not None:
            self._bar.update(max(0.0, min(periods, self.n_periods) - self._bar.n))
        full = min(int(periods + 1e-6), self.n_periods)
        while self.done_periods < full:
            self.done_periods += 1
            if self._bar is None:
                elapsed = time.monotonic() - self.solve_t0
                done = max(t - self.t_start, 1e-30)
                left = elapsed * max(self.n_periods * self.period - t, 0.0) / done
                self._line(f"solving: period {self.done_periods}/{self.n_periods} simulated "
                           f"(t = {t:.6g} s), {elapsed:.0f} s elapsed, ETA {left:.0f} s")

    def close(self):
        if self._bar is not None:
            self._bar.close()
            self._bar = None
