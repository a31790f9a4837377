"""The DEAP baseline (issue 17): gaitkit's CGA written the way a DEAP user would, on the project's numpy evaluator.

Same algorithm as the default :class:`gaitkit.cga.config.Config` paper experiment (docs/cga.md): sigma-scaled
roulette-wheel selection, elitism, circular and gene-by-gene crossover, the two mutation types, repair of empty
cycles, Gene-by-Gene Evaluation of one or two offspring, restarts of stalled populations, each population's
champion kept outside it. Different random streams (Python's ``random``, as DEAP's tools use), so not
bit-identical to gaitkit, only the same search.

DEAP way: ``creator`` types (an individual is a flat list of ints: the genes' activations, then their
repetitions, then the coordinators and the inhibitors), a ``base.Toolbox`` holding the operators, ``tools``
where DEAP has the operator (``initIterate``/``initRepeat``, ``selBest`` for the elite, ``HallOfFame(1)`` for
the champion, ``selTournament``, ``Statistics``/``Logbook``), the CGA's own operators as toolbox functions, and
DEAP's generation loop (select, clone, mate, mutate, evaluate, replace). Fitness: each generation's offspring
of a population in one call of ``gaitkit.sim.batch.total_movement`` on their first 100 activations; the
per-activation movement Gene-by-Gene Evaluation needs comes from ``gaitkit.sim.batch.movements``.

``python bench/bench_deap.py [--generations N] [--no-load]``; ``make bench`` calls :func:`bench_deap`.
"""

import argparse
import multiprocessing
import random
import time
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
from deap import base, creator, tools
from gaitkit.cga.chromosome import COORDINATOR_MASK, INHIBITOR_MASK, Chromosome
from gaitkit.cga.config import Config
from gaitkit.cga.expansion import expand
from gaitkit.cga.experiment import PAPER_POPULATIONS, run_paper_experiment
from gaitkit.sim.activation import ACTIVATION_BITS, ACTIVATION_MASK
from gaitkit.sim.analysis import tripod_in_nature
from gaitkit.sim.batch import movements, total_movement
from gaitkit.sim.model import DISTANCE_ACTIVATIONS, FITNESS_ACTIVATIONS, subunits_to_cm
from gaitkit.sim.robot import default_robot

__all__ = ["DeapPopulation", "activation_array", "bench_deap", "busy_core", "chromosome", "evolve", "make_toolbox",
           "run_deap_cga"]

#: The issue's target: gaitkit's paper experiment at least this many times faster than the DEAP one.
TARGET_RATIO = 20
#: Generations of each DEAP population ``make bench`` measures (2000 would take minutes); the figure is scaled.
BENCH_GENERATIONS = 100
#: ... and with one busy-looping process (the generation time does not depend on the generation).
BENCH_LOAD_GENERATIONS = 40

if not hasattr(creator, "CgaFitness"):           # creator types are global: create them once
    creator.create("CgaFitness", base.Fitness, weights=(1.0,))
    creator.create("CgaIndividual", list, fitness=creator.CgaFitness)

_VERTICAL, _HORIZONTAL = 0xAAA, 0x555
#: Mutation's affecter parts, as (first bit from the top, size): the coordinators' six per-leg pairs, the
#: inhibitors' five groups (leg 0's five pairs, leg 1's four, ...).
_COORDINATOR_PARTS = tuple((2 * leg, 2) for leg in range(6))
_INHIBITOR_PARTS = ((0, 5), (5, 4), (9, 3), (12, 2), (14, 1))


# --- the individual -------------------------------------------------------------------------------------------

def random_chromosome(layout):
    """A random individual's contents (every field uniform in its range), repaired."""
    genes = layout.genes
    values = [random.randint(0, ACTIVATION_MASK) for _ in range(genes)]
    values += [random.randint(0, layout.max_repetitions) for _ in range(genes)]
    values += [random.randint(0, COORDINATOR_MASK), random.randint(0, INHIBITOR_MASK)]
    repair(values, layout)
    return values


def chromosome(individual, layout):
    """The individual as a :class:`gaitkit.cga.chromosome.Chromosome`."""
    genes = layout.genes
    pairs = list(zip(individual[:genes], individual[genes:2 * genes], strict=True))
    return Chromosome(pairs[:layout.tail_length], pairs[layout.tail_length:], individual[-2], individual[-1])


def _affected(words, coordinators, inhibitors):
    """gaitkit.cga.expansion.affect on (B, genes) activations at once: the inhibitors, then the coordinators."""
    words = words.copy()
    bit = 14
    for i in range(6):
        for j in range(i + 1, 6):
            back_j = 1 << (10 - 2 * j)
            hit = ((inhibitors >> bit) & 1).astype(bool) & ((words >> (10 - 2 * i)) & 1).astype(bool) \
                & (words & back_j).astype(bool)
            words = np.where(hit, words & ~back_j, words)
            bit -= 1
    words &= ~(((words & _HORIZONTAL) << 1) & coordinators & _VERTICAL)
    words &= ~(((words & _VERTICAL) >> 1) & coordinators & _HORIZONTAL)
    return words


def activation_array(individuals, layout, count=FITNESS_ACTIVATIONS):
    """The (B, count) activations the individuals play: each one expanded (affecters applied, genes repeated),
    the tail once, then the cycle repeated; the same as ``expand(chromosome(ind)).activations(count)``."""
    genes, tail = layout.genes, layout.tail_length
    rows = np.array(individuals, dtype=np.int64)
    words = _affected(rows[:, :genes], rows[:, 2 * genes, None], rows[:, 2 * genes + 1, None])
    repetitions = rows[:, genes:2 * genes]
    out = np.empty((len(rows), count), dtype=np.int64)
    for n in range(len(rows)):
        played_tail = np.repeat(words[n, :tail], repetitions[n, :tail])[:count]
        cycle = np.repeat(words[n, tail:], repetitions[n, tail:])
        out[n, :len(played_tail)] = played_tail
        out[n, len(played_tail):] = np.resize(cycle, count - len(played_tail))
    return out


# --- the operators DEAP lacks -------------------------------------------------------------------------------

def _wheel(individuals, scaling, sigma_factor):
    """Cumulative weights of fitness-proportional selection after scaling (fitness can be negative)."""
    fitness = np.array([ind.fitness.values[0] for ind in individuals], dtype=np.float64)
    if scaling == "sigma":
        spread = fitness.std()
        scale = sigma_factor * spread if spread > 0 else 1.0
        weights = np.maximum(1 + (fitness - fitness.mean()) / scale, 0.1)
    else:                                        # windowing
        weights = fitness - fitness.min() + 1
    return np.cumsum(weights).tolist()


def sel_roulette_scaled(individuals, k, scaling="sigma", sigma_factor=1.0):
    """Roulette-wheel selection on scaled fitness (DEAP's selRoulette takes raw, positive fitness)."""
    return random.choices(individuals, cum_weights=_wheel(individuals, scaling, sigma_factor), k=k)


def sel_universal_scaled(individuals, k, scaling="sigma", sigma_factor=1.0):
    """Stochastic universal sampling on scaled fitness, the chosen shuffled into pairs."""
    wheel = np.array(_wheel(individuals, scaling, sigma_factor))
    start = random.random()
    chosen = [individuals[min(int(np.searchsorted(wheel, (start + n) / k * wheel[-1], side="right")),
                              len(individuals) - 1)] for n in range(k)]
    random.shuffle(chosen)
    return chosen


def _mix(a, b, mask):
    return (a & ~mask) | (b & mask), (b & ~mask) | (a & mask)


def cx_circular(ind1, ind2, layout):
    """One point in the tail, a section of 1..cycle-1 genes of the circular cycle swapped; each affecter to
    either child with probability 1/2."""
    genes, tail, cycle = layout.genes, layout.tail_length, layout.cycle_length
    point = random.randrange(tail + 1)
    start = random.randrange(cycle)
    length = random.randint(1, cycle - 1) if cycle > 1 else 0
    swapped = list(range(point, tail)) + [tail + (start + i) % cycle for i in range(length)]
    for g in swapped:
        for i in (g, genes + g):
            ind1[i], ind2[i] = ind2[i], ind1[i]
    for i in (-2, -1):
        if random.random() < 0.5:
            ind1[i], ind2[i] = ind2[i], ind1[i]
    return ind1, ind2


def cx_gene_by_gene(ind1, ind2, layout):
    """Per gene: the activations swapped as members (p 1/2) or crossed bit by bit, the repetitions swapped as
    members (p 1/2); the affecters crossed bit by bit."""
    genes = layout.genes
    for g in range(genes):
        if random.random() < 0.5:
            mask = ACTIVATION_MASK if random.random() < 0.5 else 0
        else:
            mask = random.getrandbits(ACTIVATION_BITS)
        ind1[g], ind2[g] = _mix(ind1[g], ind2[g], mask)
        if random.random() < 0.5:
            ind1[genes + g], ind2[genes + g] = ind2[genes + g], ind1[genes + g]
    ind1[-2], ind2[-2] = _mix(ind1[-2], ind2[-2], random.getrandbits(12))
    ind1[-1], ind2[-1] = _mix(ind1[-1], ind2[-1], random.getrandbits(15))
    return ind1, ind2


def cx_cga(ind1, ind2, layout, gene_crossover):
    """The CGA's recombination: gene-by-gene with probability ``gene_crossover``, else circular."""
    if random.random() < gene_crossover:
        return cx_gene_by_gene(ind1, ind2, layout)
    return cx_circular(ind1, ind2, layout)


def _flip_parts(value, parts, width, rate):
    for top, size in parts:
        if random.random() < rate:
            value ^= 1 << (width - 1 - top - random.randrange(size))
    return value


def mut_cga(individual, layout, rate, affecter_rate):
    """One of the two mutation types (p 1/2): gene replacement (each gene, p ``rate``, a random gene) or bit
    flips (one random bit of each gene part, p ``rate``, and of each affecter part, p ``affecter_rate``; a
    repetitions flip above the maximum is clamped)."""
    genes, top = layout.genes, layout.max_repetitions
    if random.random() < 0.5:
        for g in range(genes):
            if random.random() < rate:
                individual[g] = random.randint(0, ACTIVATION_MASK)
                individual[genes + g] = random.randint(0, top)
        return (individual,)
    repetition_bits = top.bit_length()
    for g in range(genes):
        if random.random() < rate:
            individual[g] ^= 1 << random.randrange(ACTIVATION_BITS)
        if random.random() < rate:
            individual[genes + g] = min(individual[genes + g] ^ (1 << random.randrange(repetition_bits)), top)
    individual[-2] = _flip_parts(individual[-2], _COORDINATOR_PARTS, 12, affecter_rate)
    individual[-1] = _flip_parts(individual[-1], _INHIBITOR_PARTS, 15, affecter_rate)
    return (individual,)


def repair(individual, layout):
    """A cycle that expands to nothing gets one random gene with 1..max repetitions; the rest is kept."""
    genes, tail = layout.genes, layout.tail_length
    if not any(individual[genes + tail:2 * genes]):
        individual[genes + random.randrange(tail, genes)] = random.randint(1, layout.max_repetitions)
    return individual


def refine(individual, trace, layout):
    """Gene-by-Gene Evaluation on the first cycle pass of ``trace`` (the per-activation movement of the fitness
    run): eliminate a gene whose moves sum to a loss (unless the cycle would be empty), cut a gene at its first
    repetition that moves less than the one before, then move zero-repetition genes behind the active ones."""
    genes, tail = layout.genes, layout.tail_length
    reps = individual[genes:2 * genes]
    t = sum(reps[:tail])
    cut, eliminated = {}, set()
    for g in range(tail, genes):
        if t >= len(trace):
            break
        if not reps[g]:
            continue
        moves = trace[t:min(t + reps[g], len(trace))]
        if sum(moves) < 0:
            eliminated.add(g)
        else:
            drops = [k for k in range(1, len(moves)) if moves[k] < moves[k - 1]]
            if drops:
                cut[g] = drops[0]
        t += reps[g]
    for g, k in cut.items():
        reps[g] = k
    if sum(reps[g] for g in range(tail, genes) if g not in eliminated):
        for g in eliminated:
            reps[g] = 0
    order = [g for g in range(tail, genes) if reps[g]] + [g for g in range(tail, genes) if not reps[g]]
    individual[tail:genes] = [individual[g] for g in order]
    individual[genes + tail:2 * genes] = [reps[g] for g in order]
    return individual


def evaluate_batch(individuals, robot, layout, count=FITNESS_ACTIVATIONS):
    """Fitness of every individual, one numpy-evaluator call: movement in subunits over ``count`` activations."""
    return total_movement(robot, activation_array(individuals, layout, count)).tolist()


def movement_traces(individuals, robot, layout):
    """The per-activation movement of each individual's fitness run (for Gene-by-Gene Evaluation)."""
    return movements(robot, activation_array(individuals, layout)).tolist()


# --- the toolbox and the loop ---------------------------------------------------------------------------------

def make_toolbox(robot, config):
    """A DEAP toolbox of ``config``'s CGA on ``robot``."""
    layout = config.layout
    toolbox = base.Toolbox()
    toolbox.register("chromosome", random_chromosome, layout)
    toolbox.register("individual", tools.initIterate, creator.CgaIndividual, toolbox.chromosome)
    toolbox.register("population", tools.initRepeat, list, toolbox.individual)
    if config.selection == "tournament":
        toolbox.register("select", tools.selTournament, tournsize=config.tournament_size)
    else:
        spin = sel_universal_scaled if config.selection == "universal" else sel_roulette_scaled
        toolbox.register("select", spin, scaling=config.scaling, sigma_factor=config.sigma_factor)
    toolbox.register("mate", cx_cga, layout=layout, gene_crossover=config.gene_crossover)
    toolbox.register("mutate", mut_cga, layout=layout, rate=config.mutation_rate,
                     affecter_rate=config.affecter_rate)
    toolbox.register("repair", repair, layout=layout)
    toolbox.register("refine", refine, layout=layout)
    toolbox.register("evaluate_batch", evaluate_batch, robot=robot, layout=layout)
    toolbox.register("traces", movement_traces, robot=robot, layout=layout)
    toolbox.register("distances", evaluate_batch, robot=robot, layout=layout, count=DISTANCE_ACTIVATIONS)
    return toolbox


@dataclass
class DeapPopulation:
    """One evolved population: its champion (best so far) at the end and at each snapshot, its log."""

    champion: list
    population: list         #: the last generation
    snapshots: dict          #: generation -> the champion then
    restarts: int
    logbook: tools.Logbook
    generation_seconds: list  #: wall time of each generation 1.. (not the random start)
    start_seconds: float      #: wall time of generation 0 (random start, evaluated)


def _evaluated(toolbox, individuals):
    for ind, value in zip(individuals, toolbox.evaluate_batch(individuals), strict=True):
        ind.fitness.values = (value,)
    return individuals


def evolve(toolbox, config, generations=None):
    """One population evolved for ``generations`` (default ``config.generations``), DEAP's loop with the CGA's
    elitism, Gene-by-Gene Evaluation and restarts; draws from the global ``random`` (seed it first)."""
    generations = config.generations if generations is None else generations
    size, elite = config.population, config.elite
    count = size - elite
    pairs = (count + 1) // 2
    stats = tools.Statistics(lambda ind: ind.fitness.values[0])
    for name, function in (("max", np.max), ("mean", np.mean), ("min", np.min)):
        stats.register(name, function)
    logbook = tools.Logbook()
    clock = time.perf_counter()
    population = _evaluated(toolbox, toolbox.population(n=size))
    champion = tools.HallOfFame(1)              # strictly fitter replaces it: the first of equals stays
    champion.update(population)
    logbook.record(gen=0, **stats.compile(population))
    start_seconds = time.perf_counter() - clock
    stalled = restarts = 0
    snapshots, seconds = {}, []
    for generation in range(1, generations + 1):
        clock = time.perf_counter()
        if config.restart_after and stalled >= config.restart_after:
            population = _evaluated(toolbox, toolbox.population(n=size))
            champion.update(population)
            stalled, restarts = 0, restarts + 1
        elites = [toolbox.clone(ind) for ind in tools.selBest(population, elite)]
        offspring = [toolbox.clone(ind) for ind in toolbox.select(population, 2 * pairs)]
        for child1, child2 in zip(offspring[::2], offspring[1::2], strict=True):
            if random.random() < config.crossover_rate:
                toolbox.mate(child1, child2)
        offspring = offspring[:count]
        for child in offspring:
            toolbox.mutate(child)
            toolbox.repair(child)
            del child.fitness.values
        _evaluated(toolbox, offspring)
        if config.gene_evaluation:
            targets = random.sample(range(count), 1 if random.random() < 0.5 or count < 2 else 2)
            picked = [offspring[i] for i in targets]
            refined = [toolbox.refine(toolbox.clone(ind), trace)
                       for ind, trace in zip(picked, toolbox.traces(picked), strict=True)]
            for i, better in zip(targets, _evaluated(toolbox, refined), strict=True):
                if better.fitness.values[0] >= offspring[i].fitness.values[0]:
                    offspring[i] = better
        population[:] = elites + offspring
        before = champion[0].fitness.values[0]
        champion.update(population)
        stalled = 0 if champion[0].fitness.values[0] > before else stalled + 1
        logbook.record(gen=generation, **stats.compile(population))
        if generation in config.snapshots:
            snapshots[generation] = toolbox.clone(champion[0])
        seconds.append(time.perf_counter() - clock)
    return DeapPopulation(toolbox.clone(champion[0]), population, snapshots, restarts, logbook, seconds,
                          start_seconds)


def run_deap_cga(robot, config=None, seed=0, populations=PAPER_POPULATIONS, generations=None):
    """The paper experiment in DEAP: ``populations`` populations (seeds seed..), one after the other."""
    config = Config() if config is None else config
    toolbox = make_toolbox(robot, config)
    results = []
    for k in range(populations):
        random.seed(seed + k)
        results.append(evolve(toolbox, config, generations))
    return toolbox, results


def distances_cm(toolbox, individuals):
    """Each individual's distance in 300 activations, in cm."""
    return [subunits_to_cm(d) for d in toolbox.distances(individuals)]


# --- the benchmark --------------------------------------------------------------------------------------------

def _busy(started, stop):
    started.set()
    while not stop.is_set():
        for _ in range(100_000):
            pass


@contextmanager
def busy_core():
    """One other process busy-looping on one core for the duration."""
    context = multiprocessing.get_context("spawn")
    started, stop = context.Event(), context.Event()
    process = context.Process(target=_busy, args=(started, stop), daemon=True)
    process.start()
    try:
        if not started.wait(120):
            raise RuntimeError("the busy-looping process did not start")
        yield
    finally:
        stop.set()
        process.join(10)
        if process.is_alive():
            process.terminate()


def _gaitkit_seconds(robot, config):
    start = time.perf_counter()
    result = run_paper_experiment(robot, config)
    return time.perf_counter() - start, result


def _deap_seconds(robot, config, generations):
    """The DEAP experiment for ``generations`` per population, and its time scaled to ``config.generations``:
    each population's random start as measured plus its mean generation time times the full generations."""
    toolbox, results = run_deap_cga(robot, config, generations=generations)
    measured = sum(p.start_seconds + sum(p.generation_seconds) for p in results)
    scaled = sum(p.start_seconds + np.mean(p.generation_seconds) * config.generations for p in results)
    return measured, scaled, toolbox, results


def _line(name, value, unit, text):
    """A line in bench/run.py's style; a name longer than the column pushes the value, not its right edge."""
    print(f"{name:<14} {value:>{12 - max(len(name) - 14, 0)},.{1 if unit == 'x' else 2}f} {unit:<3} {text}")


@contextmanager
def _nothing():
    yield


def bench_deap(generations=BENCH_GENERATIONS, load_generations=BENCH_LOAD_GENERATIONS, load=True):
    """``make bench``'s DEAP lines: gaitkit's paper experiment and the DEAP one, idle and with one busy core."""
    robot = default_robot()
    config = Config()
    run_paper_experiment(robot, Config(generations=3, snapshots=(3,)))   # load the compiled kernels
    random.seed(12345)
    evolve(make_toolbox(robot, config), config, 5)                      # warm up numpy and DEAP
    runs = [("", min(generations, config.generations), _nothing)]
    if load:
        runs.append(("-load", min(load_generations, config.generations), busy_core))
    for suffix, measured_generations, condition in runs:
        with condition():
            gaitkit, result = _gaitkit_seconds(robot, config)
            measured, deap, toolbox, results = _deap_seconds(robot, config, measured_generations)
        where = ", with one busy-looping process on one core" if suffix else ""
        how = ("run in full" if measured_generations == config.generations else
               f"DEAP {measured_generations} generations measured, scaled to {config.generations}")
        ratio = deap / gaitkit
        verdict = "meets" if ratio >= TARGET_RATIO else "MISSES"
        _line(f"cga/deap{suffix}", deap, "s", f"{PAPER_POPULATIONS} x {config.population} x {config.generations} "
              f"generations in DEAP on sim.batch ({how}; {measured:.2f} s measured{where})")
        _line(f"cga/vs-deap{suffix}", ratio, "x", f"DEAP over gaitkit's paper experiment, {gaitkit:.2f} s in the same "
              f"run{where} ({verdict} the issue's {TARGET_RATIO} x)")
        if not suffix:
            _report_quality(robot, config, measured_generations, result, toolbox, results)


def _report_quality(robot, config, generations, result, toolbox, results):
    """Same algorithm, same range: both experiments' mean best distance at the last generation DEAP ran (and at
    each snapshot within it), and DEAP's tripods there."""
    champions = [p.champion for p in results]
    deap_cm = float(np.mean(distances_cm(toolbox, champions)))
    tripods = sum(tripod_in_nature(robot, expand(chromosome(c, config.layout))) for c in champions)
    theirs = np.mean([subunits_to_cm(p.stats[generations].best_distance) for p in result.populations])
    _line("cga/deap-best", deap_cm, "cm", f"DEAP's mean best distance at generation {generations}, "
          f"{tripods}/{len(champions)} tripods in nature (gaitkit's: {theirs:.2f} cm; at {config.generations}: "
          f"{result.mean_distance_cm()[config.generations]:.2f} cm, {sum(result.tripods_in_nature())}/"
          f"{len(result.populations)} tripods in nature)")
    snapshots = [g for g in config.snapshots if g <= generations]
    if len(snapshots) > 1:
        means = {g: np.mean(distances_cm(toolbox, [p.snapshots[g] for p in results])) for g in snapshots}
        print("cga/deap-fig4  " + ", ".join(f"{g}: {means[g]:.2f} cm (gaitkit {result.mean_distance_cm()[g]:.2f})"
                                           for g in snapshots))
        restarts = sum(p.restarts for p in results)
        print(f"cga/deap-rest  {restarts:12d}     restarts over the {len(results)} DEAP populations "
              f"(gaitkit: {sum(p.stats[-1].restarts for p in result.populations)})")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=BENCH_GENERATIONS,
                        help=f"DEAP generations per population to measure (default {BENCH_GENERATIONS}; 2000: in full)")
    parser.add_argument("--load-generations", type=int, default=BENCH_LOAD_GENERATIONS,
                        help=f"the same with a busy-looping process (default {BENCH_LOAD_GENERATIONS})")
    parser.add_argument("--no-load", action="store_true", help="skip the run with a busy-looping process")
    arguments = parser.parse_args()
    bench_deap(arguments.generations, arguments.load_generations, load=not arguments.no_load)


if __name__ == "__main__":
    main()
