# amaranth: UnusedElaboratable=no
"""The cache of compiled CXXRTL simulators: a hit gives the very simulator, a change of any input misses,
and entries appear whole or not at all."""

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from amaranth.hdl import Module, Mux, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import Out
from gaitkit.hdl import simcache
from gaitkit.hdl.cxxrtl import compile_simulator

CYCLES = 3 * 240_000


class Tiny(wiring.Component):
    """The least design the cache stores: one counter over a 1000-cycle period, and on each ``pwm`` bit ``s`` a
    pulse of ``width + s`` cycles a period. The cache sees only its Verilog text, so a small design tests it as
    well as the controller does, at a fraction of the C++ to compile; another ``width`` is another design."""

    def __init__(self, width=100):
        self.width = width
        super().__init__({"pwm": Out(12)})

    def elaborate(self, platform):
        m = Module()
        count = Signal(range(1000))
        m.d.sync += count.eq(Mux(count == 999, 0, count + 1))
        for s in range(12):
            m.d.comb += self.pwm[s].eq(count < self.width + s)
        return m


def _same(a, b):
    return a.held == b.held and all(np.array_equal(x, y) for x, y in zip(a.rises + a.widths, b.rises + b.widths,
                                                                         strict=True))


def test_a_second_compile_is_a_hit_that_simulates_the_same(tmp_path, monkeypatch):
    # Both at once, as two test workers or two terminals would: the second waits for the first's build
    # (simcache.building) and takes its entry instead of compiling it again.
    monkeypatch.setenv("GAITKIT_CACHE_DIR", str(tmp_path / "cache"))
    with ThreadPoolExecutor(2) as pool:
        made = list(pool.map(lambda folder: compile_simulator(Tiny(), tmp_path / folder),
                             ("one", "two")))
    first, second = sorted(made, key=lambda simulator: simulator.cached)
    assert (first.cached, second.cached) == (False, True)
    assert second.verilog_sha256 == first.verilog_sha256
    assert sorted(p.name for p in second.executable.parent.iterdir()) == ["design.cc", "harness.cc", "simulate",
                                                                          "top.v"]
    pulses = first.run(CYCLES)
    assert [set(w.tolist()) for w in pulses.widths] == [{100 + s} for s in range(12)]      # a pulse a period
    assert _same(pulses, second.run(CYCLES))
    entries = [p for p in (tmp_path / "cache" / "cxxrtl").iterdir() if p.is_dir()]
    assert len(entries) == 1 and sorted(p.name for p in entries[0].iterdir()) == sorted(simcache.FILES)
    # Another design is another entry; no cache at all compiles and stores nothing.
    other = compile_simulator(Tiny(width=101), tmp_path / "three")
    assert not other.cached and len([p for p in (tmp_path / "cache" / "cxxrtl").iterdir() if p.is_dir()]) == 2
    assert not compile_simulator(Tiny(), tmp_path / "four", cache=False).cached


def test_every_input_is_in_the_key():
    compiler = "/usr/bin/true"        # answers --version with nothing, quickly
    base = ("module top; endmodule", "top", 12, "harness", compiler, ["-O3"], "/include")
    keys = {simcache.key(*base)}
    for position, changed in ((0, "module top; wire x; endmodule"), (1, "other"), (2, 11), (3, "harness 2"),
                              (4, "/bin/true"), (5, ["-O2"]), (6, "/include2")):
        parts = list(base)
        parts[position] = changed
        keys.add(simcache.key(*parts))
    assert len(keys) == 8
    # Parts are separated: moving text from one part to the next is another key.
    assert simcache.key("ab", "c", *base[2:]) != simcache.key("a", "bc", *base[2:])


def test_entries_are_whole_and_the_first_one_stays(tmp_path):
    work = tmp_path / "work"
    work.mkdir()
    for name in simcache.FILES:
        (work / name).write_text(name)
    assert not simcache.lookup("k", tmp_path / "elsewhere", root=tmp_path / "cache")
    simcache.publish("k", work, root=tmp_path / "cache")
    (work / "simulate").write_text("a later build")
    simcache.publish("k", work, root=tmp_path / "cache")         # already there: kept as it was
    assert [p.name for p in (tmp_path / "cache" / "cxxrtl").iterdir()] == ["k"]   # no staging folder left
    (work / "simulate").unlink()
    assert simcache.lookup("k", work, root=tmp_path / "cache")
    assert (work / "simulate").read_text() == "simulate"
    # A half entry (a file missing) is no entry.
    os.remove(tmp_path / "cache" / "cxxrtl" / "k" / "design.cc")
    assert not simcache.lookup("k", work, root=tmp_path / "cache")
    # An unwritable cache is no error: the simulator was built, only not stored.
    (tmp_path / "file").write_text("")
    simcache.publish("k2", work, root=tmp_path / "file")
