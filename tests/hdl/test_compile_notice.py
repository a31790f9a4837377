"""compile_simulator says it is compiling before g++ runs, and says nothing for a simulator from the cache."""

from amaranth import Module, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import Out
from gaitkit.hdl import cxxrtl


class _Blink(wiring.Component):
    """The least design compile_simulator takes: a pwm output clocked by sync."""

    pwm: Out(1)

    def elaborate(self, platform):
        m = Module()
        toggle = Signal()
        m.d.sync += toggle.eq(~toggle)
        m.d.comb += self.pwm.eq(toggle)
        return m


def test_the_notice_comes_before_a_build_and_not_for_a_cached_simulator(tmp_path, monkeypatch):
    events = []
    monkeypatch.setattr(cxxrtl, "_build", lambda *args: events.append("build"))
    cxxrtl.compile_simulator(_Blink(), tmp_path / "a", cache=False, notice=events.append)
    assert events == [cxxrtl.COMPILING, "build"]
    events.clear()
    monkeypatch.setattr(cxxrtl.simcache, "lookup", lambda entry, work_dir, root=None: True)
    simulator = cxxrtl.compile_simulator(_Blink(), tmp_path / "b", cache=True, notice=events.append)
    assert events == [] and simulator.cached
