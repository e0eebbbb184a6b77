"""The coast issue (15): a bed, wet and dry fronts and friction, against exact solutions.

The tolerances follow from the numerics: a lake at rest is balanced term by term (round-off
only); Manning's friction is integrated exactly for a uniform current; the wet-dry cases are
first order at the front, so an error the issue bounds at dx = 0.005 is allowed twice that
at twice the spacing. The cases the scheme still fails are strict expected failures with
the measured failure in the reason (docs/coast.md has the numbers).
"""

import math

import numpy as np
import pytest

import shallowsph as ss

G = 9.81


def _max_speed(sim):
    return float(np.max(np.linalg.norm(sim.particles()["velocity"], axis=1)))


BEDS_1D = {
    "bump": (lambda p: 0.3 * np.exp(-((p[:, 0] - 2.0) ** 2) / 0.5), 0.6),
    "step": (lambda p: np.where(p[:, 0] > 1.6, 0.25, 0.0), 0.5),
    "island": (lambda p: 0.8 * np.exp(-((p[:, 0] - 2.0) ** 2) / 0.8), 0.5),
}


@pytest.mark.parametrize("name", sorted(BEDS_1D))
def test_a_lake_at_rest_stays_at_rest_over_any_bed_for_long_in_1d(name):
    """SWASHES' lakes at rest (a bump, a step, an emerged island), 1e4 steps: round-off."""
    bed, level = BEDS_1D[name]
    sim = ss.Simulation(ss.Scene(lo=(0.0,), hi=(4.0,), dx=0.02, bed=bed, level=level))
    volume = sim.diagnostics()["volume"]
    sim.run(steps=10_000)
    assert _max_speed(sim) < 1e-10
    assert sim.diagnostics()["volume"] == volume


@pytest.mark.parametrize("name", ["bump", "step"])
def test_a_lake_at_rest_stays_at_rest_over_a_bed_for_long_in_2d(name):
    bed2 = {
        "bump": lambda p: 0.3 * np.exp(-((p[:, 0] - 1.5) ** 2 + (p[:, 1] - 1.5) ** 2) / 0.5),
        "step": lambda p: np.where(p[:, 0] > 1.2, 0.25, 0.0),
    }[name]
    level = {"bump": 0.6, "step": 0.5}[name]
    sim = ss.Simulation(ss.Scene(lo=(0.0, 0.0), hi=(3.0, 3.0), dx=0.25, bed=bed2, level=level))
    sim.run(steps=10_000)
    assert _max_speed(sim) < 1e-10


def test_a_lake_at_rest_on_an_oblique_beach_stays_at_rest_in_2d():
    """A shoreline at 30 degrees to the lattice: a staircase of one-sided edge particles."""
    n = np.array([math.cos(math.radians(30)), math.sin(math.radians(30))])
    sim = ss.Simulation(ss.Scene(lo=(0.0, 0.0), hi=(2.0, 2.0), dx=0.1,
                                 bed=lambda p: 0.1 * (p @ n), level=0.12))
    sim.run(steps=10_000)
    assert _max_speed(sim) < 1e-10


def _jittered(dim, n, dx, jitter, seed=3):
    """A lattice of n^dim particles at spacing dx, each moved by up to `jitter` dx per axis:
    the disorder a run leaves (the kernel's incompleteness reaches 0.2 at 0.1 dx in 2D, an
    edge's is 0.6)."""
    rng = np.random.default_rng(seed)
    lattice = np.stack(np.meshgrid(*[np.arange(n)] * dim, indexing="ij"), -1).reshape(-1, dim)
    return (lattice + 0.5) * dx + rng.uniform(-jitter, jitter, lattice.shape) * dx


def _bump(n, dx):
    centre = 0.5 * n * dx
    return lambda q: 0.3 * np.exp(-np.sum((q - centre) ** 2, axis=1) / 0.5)


@pytest.mark.parametrize("bed", ["flat", "bump"])
@pytest.mark.parametrize("dim, n, dx, steps", [(1, 200, 0.02, 10_000), (2, 30, 0.1, 5_000)])
def test_a_lake_at_rest_on_a_disordered_arrangement_over_a_bed_stays_at_rest(bed, dim, n, dx,
                                                                             steps):
    """Particles placed anywhere (Scene.from_particles over a bed: flat at z_b = 0, which
    takes the wet-dry scheme, or a bump), jittered by up to 0.1 dx: at rest for long, to
    round-off. Two faults moved such lakes, neither seen on a lattice:
    - the free edge's dry-side push fired on disordered interior particles (their kernel
      incompleteness is as large as an edge's), with its conservative sum without a
      background pressure: 2.6e-2 m/s over the flat bed in 2D;
    - the pressure blend's weight, linear in the compression round-off makes, multiplied the
      conservative sum's geometric error: over the bump 1e-15 -> 7e-3 m/s in 1000 steps in
      2D, 0.02 m/s in 1D (docs/coast.md)."""
    p = _jittered(dim, n, dx, 0.1)
    ground = 0.0 if bed == "flat" else _bump(n, dx)
    scene = ss.Scene.from_particles((0.0,) * dim, (n * dx,) * dim, p, area=dx**dim,
                                    bed=ground, level=0.6)
    sim = ss.Simulation(scene)
    volume = sim.diagnostics()["volume"]
    sim.run(steps=steps)
    assert _max_speed(sim) < 1e-10
    assert sim.diagnostics()["volume"] == volume


def test_a_scene_from_particles_takes_a_bed():
    dx = 0.1
    p = _jittered(2, 10, dx, 0.1)
    bump = lambda q: 0.3 * np.exp(-((q[:, 0] - 0.5) ** 2 + (q[:, 1] - 0.5) ** 2) / 0.1)
    scene = ss.Scene.from_particles((0.0, 0.0), (1.0, 1.0), p, area=dx**2, bed=bump, level=0.6,
                                    friction=ss.Manning(0.02))
    sim = ss.Simulation(scene)
    parts = sim.particles()
    # The default depth is the lake at rest on the bed as the simulation samples it.
    assert np.array_equal(parts["bed"], scene.bed_at(p))
    assert np.allclose(parts["depth"] + parts["bed"], 0.6, rtol=0, atol=1e-15)
    assert sim.diagnostics()["volume"] == pytest.approx(np.sum((0.6 - scene.bed_at(p)) * dx**2))
    with pytest.raises(ValueError, match="`level` is the still-water surface"):
        ss.Scene.from_particles((0.0, 0.0), (1.0, 1.0), p, depth=np.ones(len(p)), level=0.6)
    with pytest.raises(ValueError, match="`depth` is required without a `bed`"):
        ss.Scene.from_particles((0.0, 0.0), (1.0, 1.0), p)
    with pytest.raises(ValueError, match="on dry ground"):
        ss.Scene.from_particles((0.0, 0.0), (1.0, 1.0), p, bed=bump, level=0.1)


@pytest.mark.slow
@pytest.mark.parametrize("dx", [0.1, 0.15])
def test_a_lake_at_rest_around_a_2d_island_stays_at_rest(dx):
    """SWASHES' emerged bump in 2D, 1e4 steps: round-off. Around the island the shoreline
    cuts the lattice in every direction; before the pressure blend had a floor (docs/scheme.md,
    finding 10) the shallowest ring had a growing static mode, and max |v| reached 1.2e-4 m/s
    at dx 0.15 from round-off."""
    bed = lambda p: 0.8 * np.exp(-((p[:, 0] - 1.5) ** 2 + (p[:, 1] - 1.5) ** 2) / 0.8)
    sim = ss.Simulation(ss.Scene(lo=(0.0, 0.0), hi=(3.0, 3.0), dx=dx, bed=bed, level=0.5))
    volume = sim.diagnostics()["volume"]
    sim.run(steps=10_000)
    assert _max_speed(sim) < 1e-10
    assert sim.diagnostics()["volume"] == volume


def _ritter_error(sim, t, h0=1.0):
    xs = np.linspace(-0.9 * math.sqrt(G * h0) * t * 1.5, 1.6 * math.sqrt(G * h0) * t, 600)
    depth, _ = ss.analysis.ritter(xs, t, h0)
    pts = xs[:, None] if sim.dim == 1 else np.c_[xs, np.full_like(xs, 0.5 * sim.scene.hi[1])]
    h = np.nan_to_num(sim.depth_at(pts))
    wet = depth > 0
    return float(np.mean(np.abs(h[wet] - depth[wet])))


def test_ritters_dry_dam_break_has_the_exact_depth_profile_in_1d():
    """Issue 15: mean |error| <= 1 % of h0 at dx = 0.005; first order at the front, so 2 %
    at dx = 0.01 (measured 0.25 %)."""
    scene = ss.Scene(lo=(-8.0,), hi=(12.0,), dx=0.01, bed=0.0, level=1.0,
                     eta=lambda p: np.where(p[:, 0] < 0.0, 0.0, -1.0))
    sim = ss.Simulation(scene)
    volume = sim.diagnostics()["volume"]
    sim.run(until=1.0)
    assert _ritter_error(sim, 1.0) <= 0.02
    assert sim.diagnostics()["volume"] == volume
    # The front moves on dry ground and every particle stays finite and wet.
    p = sim.particles()
    assert np.all(np.isfinite(p["depth"])) and np.all(p["depth"] > 0)
    assert p["position"][:, 0].max() > 0.7 * 2 * math.sqrt(G)
    # The thinning tip's smoothing length stays bounded (unlimited, it was 36x the lattice's).
    from shallowsph.scene import MAX_SMOOTHING_GROWTH
    assert p["smoothing_length"].max() <= MAX_SMOOTHING_GROWTH * 1.3 * 0.01 * (1 + 1e-12)


def test_ritters_dry_dam_break_has_the_exact_depth_profile_in_2d():
    """The planar dam break in a walled channel: the 1D solution, and it stays planar."""
    scene = ss.Scene(lo=(-4.0, 0.0), hi=(6.0, 0.4), dx=0.04, bed=0.0, level=1.0,
                     eta=lambda p: np.where(p[:, 0] < 0.0, 0.0, -1.0))
    sim = ss.Simulation(scene)
    sim.run(until=0.5)
    # dx = 0.04 is 8x the spacing: 8 % by first order (measured 2.8 %).
    assert _ritter_error(sim, 0.5) <= 0.08
    assert np.max(np.abs(sim.particles()["velocity"][:, 1])) < 1e-9


@pytest.mark.parametrize("dim, until", [(1, 2.0), (2, 0.5)])
def test_a_split_front_onto_a_dry_bed_runs_no_faster_than_any_water_can(dim, until):
    """Ritter's dam break with the domain's particles split as they stretch
    (`split_spacing`): the water that runs onto the dry bed has u + 2c = 2 c0 in the exact
    fan, so no particle may move faster than 2 c0 and the front cannot pass 2 c0 t. The split
    tip once ran at 1.12-1.14 x 2 c0 in 1D and 1.24 in 2D (its daughters carried their
    parent's depth), ahead of the exact front by more as dx fell; the free edge's invariant
    bound (rust/core/src/equations/invariant.rs) keeps it to what its neighbours had. 1D to
    2 s (the rarefaction reaches the wall at 3.8 s), and the 2D walled channel, which stays
    planar. The depth profile keeps the unsplit tests' bounds (first order: 2 % at dx 0.01, 8 %
    at 0.04); measured 0.105 % (1D, 2 s) and 0.97 % (2D, 0.5 s), the leading particle 4.6 % and
    19.9 % behind the exact front. Without the bound both fail at once: 1D 6.64 m/s at
    0.25 s, 2D 6.39 m/s at 0.31 s, against 2 c0 = 6.26 m/s."""
    c0 = math.sqrt(G)
    if dim == 1:
        scene = ss.Scene(lo=(-12.0,), hi=(16.0,), dx=0.01, bed=0.0, level=1.0,
                         eta=lambda p: np.where(p[:, 0] < 0.0, 0.0, -1.0))
        split, bound = 2.0, 0.02
    else:
        scene = ss.Scene(lo=(-4.0, 0.0), hi=(6.0, 0.4), dx=0.04, bed=0.0, level=1.0,
                         eta=lambda p: np.where(p[:, 0] < 0.0, 0.0, -1.0))
        split, bound = 1.5, 0.08
    sim = ss.Simulation(scene, split_spacing=split)
    n, volume = len(sim), sim.diagnostics()["volume"]
    for t in np.linspace(until / 8, until, 8):
        sim.run(until=float(t))
        p = sim.particles()
        assert np.max(p["velocity"][:, 0]) <= 2 * c0, t
        assert np.max(p["position"][:, 0]) <= 2 * c0 * t, t
    assert len(sim) > n  # the tip was split
    assert _ritter_error(sim, until) <= bound
    assert sim.diagnostics()["volume"] == pytest.approx(volume, rel=1e-14)
    if dim == 2:
        assert np.max(np.abs(sim.particles()["velocity"][:, 1])) < 1e-9


def _thacker(dim, dx, periods=3.0, a=1.0, h0=0.5, amplitude=0.5):
    omega = math.sqrt(2 * G * h0) / a
    period = 2 * math.pi / omega
    if dim == 1:
        lo, hi = (-2.0,), (2.0,)
        bed = lambda p: h0 * (p[:, 0] ** 2 / a**2 - 1.0)
    else:
        lo, hi = (-2.0, -2.0), (2.0, 2.0)
        bed = lambda p: h0 * ((p[:, 0] ** 2 + p[:, 1] ** 2) / a**2 - 1.0)
    eta0 = lambda p: ss.analysis.thacker_planar(p[:, 0], 0.0, a, h0, amplitude)[0]
    sim = ss.Simulation(ss.Scene(lo=lo, hi=hi, dx=dx, bed=bed, level=0.0, eta=eta0))
    volume = sim.diagnostics()["volume"]
    errors, shore = [], []
    for t in np.linspace(period / 8, periods * period, 12):
        sim.run(until=t)
        surface, _, (left, right) = ss.analysis.thacker_planar(np.linspace(-2, 2, 401), t, a,
                                                               h0, amplitude)
        xs = np.linspace(left + 2 * dx, right - 2 * dx, 200)
        pts = xs[:, None] if dim == 1 else np.c_[xs, np.zeros_like(xs)]
        eta = ss.analysis.thacker_planar(xs, t, a, h0, amplitude)[0]
        errors.append(np.nanmean(np.abs(sim.surface_at(pts) - eta)))
        x = sim.particles()["position"]
        if dim == 2:  # the row nearest the axis y = 0, against the shoreline at its y
            row = np.abs(x[:, 1] - 0.5 * dx) < 0.25 * dx
            x = x[row]
            y = float(np.mean(x[:, 1]))
            alpha = amplitude * omega / G * math.cos(omega * t)
            beta = amplitude**2 / (2 * G) * math.sin(omega * t) ** 2
            qa, qc = h0 / a**2, -h0 - beta + h0 * y**2 / a**2
            root = math.sqrt(alpha**2 - 4 * qa * qc)
            left, right = (-alpha - root) / (2 * qa), (-alpha + root) / (2 * qa)
        shore.append(max(abs(x[:, 0].min() - left), abs(x[:, 0].max() - right)))
    return np.mean(errors) / (amplitude * omega / G * a), max(shore) / dx, sim, volume


@pytest.mark.parametrize("dim, dx", [(1, 0.02), (2, 0.1)])
def test_thackers_planar_oscillation_keeps_its_surface_and_shoreline_over_three_periods(dim, dx):
    """Issue 15: mean |surface error| <= 2 % of the amplitude, shorelines within 2 dx, volume
    exact, over three periods."""
    error, shore, sim, volume = _thacker(dim, dx)
    assert error <= 0.02, error
    assert shore <= 2.0, shore
    assert sim.diagnostics()["volume"] == pytest.approx(volume, rel=1e-14)


@pytest.mark.parametrize("dim", [1, 2])
def test_manning_friction_decays_a_uniform_current_as_the_exact_solution(dim):
    """u(t) = u0 / (1 + g n^2 u0 t / h^(4/3)), over the time it halves, within 0.5 %."""
    n, depth, u0 = 0.03, 0.5, 1.0
    lo, hi = (0.0,) * dim, (2.0,) * dim
    sides = {s: "periodic" for s in ("x-", "x+", "y-", "y+")[: 2 * dim]}
    velocity = lambda p: np.c_[np.full(len(p), u0), np.zeros((len(p), dim - 1))]
    scene = ss.Scene(lo=lo, hi=hi, dx=0.1, depth=depth, velocity=velocity, boundaries=sides,
                     friction=ss.Manning(n))
    sim = ss.Simulation(scene)
    k = G * n**2 / depth ** (4 / 3)
    for t in np.linspace(0.25, 1.0, 4) / (k * u0):
        sim.run(until=t)
        exact = u0 / (1 + k * u0 * t)
        assert np.allclose(sim.particles()["velocity"][:, 0], exact, rtol=5e-3)


def test_a_gridded_roughness_decays_each_column_of_a_current_at_its_own_rate():
    """A raster of Manning's n varying across a 2D channel (n = 0.02 ... 0.04 over x), the
    current along y, periodic, for 8.5 s, while the roughest column's current falls by 25 %:
    each particle's current decays as the exact solution at the n the raster gives under it,
    but for the scheme's shear stress between columns of different speeds. That is O(dx^2)
    of the profile's curvature (measured 0.43 % at dx 0.1, 0.07 % at 0.05), so the error
    must fall at order >= 1.5 and be within the issue's 0.5 % at dx 0.05."""
    depth, u0 = 0.5, 1.0
    xs = np.linspace(0.0, 2.0, 81)
    n_x = 0.03 + 0.01 * np.cos(np.pi * xs)
    roughness = ss.Bathymetry(x=xs, y=np.array([0.0, 2.0]), elevation=np.tile(n_x, (2, 1)))
    sides = {s: "periodic" for s in ("x-", "x+", "y-", "y+")}
    errors = []
    for dx in (0.1, 0.05):
        scene = ss.Scene(lo=(0.0, 0.0), hi=(2.0, 2.0), dx=dx, depth=depth,
                         velocity=lambda p: np.c_[np.zeros(len(p)), np.full(len(p), u0)],
                         boundaries=sides, friction=ss.Manning(roughness))
        sim = ss.Simulation(scene)
        x = sim.particles()["position"][:, 0]
        k = G * np.interp(x, xs, n_x) ** 2 / depth ** (4 / 3)
        # A third of the way to the roughest column's halving (its current falls by 25 %).
        until = 1.0 / (3.0 * k.max() * u0)
        sim.run(until=until)
        exact = u0 / (1 + k * u0 * until)
        errors.append(float(np.max(np.abs(sim.particles()["velocity"][:, 1] / exact - 1))))
    assert math.log2(errors[0] / errors[1]) >= 1.5, errors
    assert errors[1] <= 0.005, errors


def test_friction_never_reverses_a_flow_as_the_depth_goes_to_zero():
    scene = ss.Scene(lo=(0.0,), hi=(2.0,), dx=0.1, depth=1e-4,
                     velocity=lambda p: np.full((len(p), 1), 5.0),
                     boundaries={"x-": "periodic", "x+": "periodic"}, friction=ss.Manning(0.1))
    sim = ss.Simulation(scene)
    sim.run(until=1.0)
    u = sim.particles()["velocity"][:, 0]
    assert np.all(np.isfinite(u)) and np.all(u > 0) and np.all(u < 5.0)


@pytest.mark.parametrize("dim", [1, 2])
def test_a_lake_at_rest_against_a_wall_up_a_slope_stays_at_rest_for_long(dim):
    """A lake on a plane bed rising toward the walls (in 2D toward x+ and y+, its shoreline
    crossing both walls near their corner), 1e4 steps: round-off. A wall image mirrors its
    particle's surface and stands on the bed continued through the wall, so its depth is
    the particle's less twice the bed's rise to the wall; the pair terms balance across the
    wall as inside, and the images the surface does not cover (near the dry corner) are
    dropped."""
    if dim == 1:
        scene = ss.Scene(lo=(0.0,), hi=(2.0,), dx=0.02, bed=lambda p: 0.1 * p[:, 0], level=0.25)
    else:
        scene = ss.Scene(lo=(0.0, 0.0), hi=(2.0, 2.0), dx=0.1,
                         bed=lambda p: 0.1 * p[:, 0] + 0.05 * p[:, 1], level=0.28)
    sim = ss.Simulation(scene)
    volume = sim.diagnostics()["volume"]
    sim.run(steps=10_000)
    assert _max_speed(sim) < 1e-10
    assert sim.diagnostics()["volume"] == volume


@pytest.mark.parametrize("dim", [1, 2])
def test_the_depth_sampled_on_a_wall_over_a_slope_is_the_lakes(dim):
    """On the lattice's mirror lines along a wall over a sloping bed (the wall itself, in 2D
    also between rows), particles and images stand symmetric about the point, and with the
    images' depth the lake's linear depth continued through the wall, the kernel's
    interpolation is exact there, to round-off; the surface is the level. With the images'
    depth their particles' own, the depth sampled on the wall was 1.4 mm (2.8 %) too deep in
    1D, 6 mm in 2D."""
    if dim == 1:
        scene = ss.Scene(lo=(0.0,), hi=(2.0,), dx=0.02, bed=lambda p: 0.1 * p[:, 0], level=0.25)
        points = np.array([[2.0], [1.99], [1.5]])
    else:
        scene = ss.Scene(lo=(0.0, 0.0), hi=(2.0, 2.0), dx=0.1,
                         bed=lambda p: 0.1 * p[:, 0] + 0.05 * p[:, 1], level=0.28)
        points = np.array([[2.0, 0.5], [2.0, 1.0], [1.0, 0.0], [1.0, 1.0]])
    sim = ss.Simulation(scene)
    level = scene.level
    sample = sim.sample(points)
    assert np.allclose(sample["depth"], level - scene.bed_at(points), rtol=0, atol=1e-14)
    assert np.allclose(sample["surface"], level, rtol=0, atol=1e-14)


@pytest.mark.parametrize("dim", [1, 2])
def test_water_left_at_a_wall_up_a_dry_slope_falls_as_anywhere_on_it(dim):
    """A film the swash leaves at a wall up a beach, too thin to press against it (its
    surface lies below the bed continued through the wall): it falls down the slope exactly
    as the same water does in the middle of the slope (its rates to round-off over 0.3 s), in
    2D from the corner of two walls. When a wall image stood on its particle's own bed, the
    bed had a ridge at every wall: the particle 1 cm from the wall fell at 0.23-0.42 of the
    slope's pull, and 0.015 along y at the corner (stuck), and in the 1D flume with its
    wall in the runup's reach such a film's depth fell until its particle stood for 10 m of
    beach and the run diverged at 28.5 s (docs/coast.md)."""
    # A puddle 5e-4 m deep at rest, its highest particle 1 cm from the high walls, and its
    # copy in the middle of the slope.
    at_wall, inside = (_flung(dim, (0.0,) * dim, (2.0,) * dim, at=(at - 0.02,) * dim, speed=0.0,
                              depth=5e-4)[0] for at in (1.99, 1.0))
    for t in (0.05, 0.1, 0.2, 0.3):
        before = [s.particles()["velocity"] for s in (at_wall, inside)]
        for s in (at_wall, inside):
            s.run(until=t)
        assert at_wall.time == inside.time
        rates = [(s.particles()["velocity"] - v) for s, v in zip((at_wall, inside), before)]
        assert np.allclose(rates[0], rates[1], rtol=1e-9, atol=1e-12), (t, rates)
    assert np.all(at_wall.particles()["position"] < 1.99)


def _film_lag(dim, dx, until):
    """A film 5 mm deep and 0.5 m long released at rest on a dry 1:10 plane, far from walls:
    how far its centroid has fallen beyond free fall, x_free - x_c [m], at ``until``. A free
    body on a plane falls with it exactly, d/dt sum m u = -g s V (its pressure is internal
    and vanishes at its dry edges)."""
    slope, film, depth = 0.1, 0.5, 0.005
    length = 0.5 * G * slope * until ** 2 + 4.0
    top = length - 1.0
    bed = lambda p: slope * p[:, 0]
    inside = lambda p: (p[:, 0] > top - film) & (p[:, 0] < top)
    scene = ss.Scene(lo=(0.0,) * dim, hi=(length,) + (1.0,) * (dim - 1), dx=dx, bed=bed,
                     level=0.0, eta=lambda p: np.where(inside(p), bed(p) + depth, 0.0))
    sim = ss.Simulation(scene)
    sim.run(until=until)
    p = sim.particles()
    centroid = np.sum(p["volume"] * p["position"][:, 0]) / p["volume"].sum()
    return top - 0.5 * film - 0.5 * G * slope * sim.time ** 2 - centroid


@pytest.mark.parametrize("dim, dx, until", [(1, 0.01, 2.0), (1, 0.01, 6.0), (2, 0.025, 2.0)])
def test_a_free_film_on_a_slope_falls_as_a_body_to_first_order_in_dx(dim, dx, until):
    """The scheme's free edges do not conserve momentum exactly over a bed: a film released
    on a plane runs ahead of free fall (0.015 m after 2 s at dx 0.01 in 1D, 0.074 m after
    6 s, 0.4 % of the slope's pull). The error is the edges', so it falls at first order
    with dx: halving dx at least 0.7 times it (0.5 is first order; measured 0.59 and 0.49 in
    1D over 2 and 6 s, 0.24 in 2D from dx 0.025, where the film is 1 m wide), over 2 s and
    over 6 s (18 m of travel). While the edge's push took the hydrostatic reconstruction's
    depth as it is, the film's back, up the slope, pushed with A - 2 h s and its front with
    A: 0.059 m after 2 s and 0.452 m after 6 s at dx 0.01 (docs/coast.md)."""
    coarse, fine = _film_lag(dim, dx, until), _film_lag(dim, dx / 2, until)
    assert abs(fine) <= 0.7 * abs(coarse), (coarse, fine)


def _flung(dim, lo, hi, at, speed, depth=0.01):
    """Particles ``depth`` [m] deep (1 cm) on a dry plane bed (slope 0.1 along x, 0.05 along
    y in 2D), at ``at`` and dx = 0.02 beside it up the slope, flung apart at ``speed`` [m/s]:
    2 in 1D, 3 in 2D (a corner, so that each has neighbours that span the plane at the
    start)."""
    dx = 0.02
    slope = np.array([0.1, 0.05][:dim])
    offsets = np.eye(dim + 1, dim)[[dim] + list(range(dim))] * dx
    directions = np.vstack([-np.ones(dim) / math.sqrt(dim), np.eye(dim)])
    position = np.asarray(at, dtype=float) + offsets
    sides = {f"{a}{s}": "wall" for a in "xy"[:dim] for s in "-+"}
    scene = ss.Scene.from_particles(lo, hi, position, depth=np.full(dim + 1, depth),
                                    velocity=speed * directions, area=dx ** dim,
                                    boundaries=sides, bed=lambda p: p @ slope, level=0.0)
    return ss.Simulation(scene), -9.81 * slope


def _alone(p):
    """Whether each particle has no other within its kernel's support, 2 max(h_i, h_j)."""
    x, h = p["position"], p["smoothing_length"]
    distance = np.linalg.norm(x[:, None] - x[None], axis=-1)
    np.fill_diagonal(distance, np.inf)
    return np.all(distance > 2 * np.maximum(h[:, None], h[None]), axis=1)


@pytest.mark.parametrize("dim", [1, 2])
def test_water_alone_on_a_dry_slope_falls_with_the_slope(dim):
    """A particle the water left alone on dry ground has no neighbour whose bed it could
    difference: it still falls with the bed's slope, dv/dt = -g grad z_b, exactly (leapfrog
    is exact for a constant acceleration). Before, such a particle felt no bed and coasted up
    a dry beach at constant speed (one at dx 0.005 climbed a 1:10 beach to the wall)."""
    lo, hi = (0.0,) * dim, (10.0,) * dim
    sim, pull = _flung(dim, lo, hi, at=(5.0,) * dim, speed=1.0)
    sim.run(until=1.5)
    assert np.all(_alone(sim.particles()))
    for t in (1.75, 2.0):
        start, before = sim.time, sim.particles()["velocity"]
        sim.run(until=t)
        p = sim.particles()
        assert np.all(_alone(p))
        rate = (p["velocity"] - before) / (sim.time - start)
        assert np.allclose(rate, pull, rtol=1e-9, atol=1e-12), rate


def test_a_row_of_water_stranded_on_a_dry_slope_falls_with_it_in_2d():
    """Two rows of particles along y (periodic, 1 cm deep) flung apart across a dry 1:10
    slope: once apart, each row is a line of particles whose neighbours span y only. Across
    the row the bed's own slope acts, along it the kernel's (zero here): both rows fall with
    -g grad z_b to round-off and stay straight. Before, the moment matrix
    was singular across the row and fell back to the identity (a row coasted up the slope),
    and where round-off left it invertible its inverse was 1e20 across the row: a 2D flume's
    runup (a = 5 cm, T = 3 s onto a 1:10 beach, dx = 0.1) diverged at 18.9 s."""
    dx, slope = 0.02, np.array([0.1, 0.0])
    n = 100  # a period of 2 m: longer than two kernel supports at the largest h
    y = (np.arange(n) + 0.5) * dx
    position = np.vstack([np.column_stack([np.full(n, 5.0 + k * dx), y]) for k in (0, 1)])
    velocity = np.repeat([[-1.0, 0.0], [1.0, 0.0]], n, axis=0)
    scene = ss.Scene.from_particles(
        (0.0, 0.0), (10.0, n * dx), position, depth=np.full(2 * n, 0.01), velocity=velocity,
        area=dx ** 2, bed=lambda p: p @ slope, level=0.0,
        boundaries={"x-": "wall", "x+": "wall", "y-": "periodic", "y+": "periodic"})
    sim = ss.Simulation(scene)
    sim.run(until=1.5)
    p = sim.particles()
    assert np.ptp(p["position"][:n, 0]) < 1e-12 and np.ptp(p["position"][n:, 0]) < 1e-12
    gap = abs(p["position"][n, 0] - p["position"][0, 0])
    assert gap > 2 * p["smoothing_length"].max()
    start, before = sim.time, p["velocity"]
    sim.run(until=2.0)
    rate = (sim.particles()["velocity"] - before) / (sim.time - start)
    assert np.allclose(rate, -9.81 * slope, rtol=1e-9, atol=1e-12), rate


@pytest.mark.slow
def test_a_steep_waves_runup_in_a_2d_flume_runs_on():
    """A regular wave a = 5 cm, T = 3 s on 0.5 m (a/H = 0.1) from a maker one wavelength wide
    runs up a 1:10 beach in a 2D flume 1 m wide (walls, dx = 0.1, the far wall at 14 m,
    within the runup's reach: 0.6 m up the beach, 10 cm above the still level) for 60 s, 20
    periods: the straight shoreline's row of particles is left on the dry beach at every
    rundown, and the swash reaches the wall. No water moves faster than a dam-break front
    from the crest's depth, 2 sqrt(g (H + 2a)), and the water budget closes. Before the
    pseudo-inverse correction the stranded row's forces were 1e9 m/s^2 and the run diverged
    at 18.9 s; before the overlap relaxation it diverged at 51.8 s with the wall at 16 m;
    while wall images stood on their particles' bed a film at the wall could not drain and
    a particle was thrown off it at 10.7 m/s at 40.1 s (docs/coast.md)."""
    length = 3.0 * math.sqrt(9.81 * 0.5)
    wave = ss.RegularWave(amplitude=0.05, period=3.0)
    scene = ss.Scene(lo=(0.0, 0.0), hi=(14.0, 1.0), dx=0.1,
                     bed=lambda p: np.maximum(0.0, (p[:, 0] - 8.0) / 10.0), level=0.5,
                     boundaries={"x-": ss.AbsorbingLayer(width=length, incident=wave),
                                 "x+": "wall", "y-": "wall", "y+": "wall"})
    sim = ss.Simulation(scene)
    start = sim.diagnostics()
    bound = 2.0 * math.sqrt(9.81 * (0.5 + 2 * 0.05))
    for t in np.arange(5.0, 60.0 + 1e-9, 5.0):
        sim.run(until=float(t))
        speed = np.linalg.norm(sim.particles()["velocity"], axis=1)
        assert np.max(speed) < bound, (t, np.max(speed))
        d = sim.diagnostics()
        assert d["volume"] == pytest.approx(start["volume"] + d["volume_exchanged"], rel=1e-12)


def test_water_alone_on_a_dry_slope_follows_its_parabola_for_long():
    """The long run: flung up a 1:10 plane at 3 m/s, a lone particle comes back down it and
    is still on the exact parabola x0 + v0 t - g s t^2 / 2 after 30 s (440 m of travel), to
    round-off (about 1e4 steps)."""
    sim, pull = _flung(1, (-500.0,), (100.0,), at=(50.0,), speed=3.0)
    sim.run(until=1.0)
    start, p = sim.time, sim.particles()
    assert np.all(_alone(p))
    x0, v0 = p["position"][:, 0], p["velocity"][:, 0]
    sim.run(until=30.0)
    t = sim.time - start
    exact = x0 + v0 * t + 0.5 * pull[0] * t ** 2
    assert np.all(_alone(sim.particles()))
    assert np.allclose(sim.particles()["position"][:, 0], exact, rtol=0, atol=1e-9 * 500), (
        sim.particles()["position"][:, 0] - exact)


def test_a_small_reservoir_in_a_large_dry_box_runs():
    """Water over a small part of a large box (a 1 m pool of 400 particles in a 50 m square
    of dry ground, a reservoir above a floodplain): the neighbour grid spans the particles,
    not the box. Spanning the box it asked for 1.5e5 cells, over its sanity limit of 64 per
    particle, and the scene was refused as a collapsed arrangement."""
    inside = lambda p: np.all(np.abs(p - 25.0) < 0.5, axis=1)
    scene = ss.Scene(lo=(0.0, 0.0), hi=(50.0, 50.0), dx=0.05, bed=0.0, level=-1.0,
                     eta=lambda p: np.where(inside(p), 1.1, 0.0),
                     boundaries={k: "wall" for k in ("x-", "x+", "y-", "y+")})
    sim = ss.Simulation(scene)
    assert len(sim) == 400
    volume = sim.diagnostics()["volume"]
    sim.run(until=0.3)
    assert sim.diagnostics()["volume"] == pytest.approx(volume, rel=1e-12)
    assert sim.memory_bytes < 2e6  # the grid follows the 400 particles


def test_the_bed_reaches_every_result_and_checkpoints_keep_it(tmp_path):
    x = np.linspace(-1.0, 5.0, 61)
    beach = ss.Bathymetry(x=x, elevation=np.maximum(0.0, 0.1 * (x - 1.0)))
    scene = ss.Scene(lo=(0.0,), hi=(4.0,), dx=0.05, bed=beach, level=0.2,
                     friction=ss.Manning(0.02))
    sim = ss.Simulation(scene)
    p = sim.particles()
    assert np.allclose(p["bed"], beach.at(p["position"]))
    assert np.allclose(p["depth"] + p["bed"], 0.2)
    # The shoreline at x = 3: wet points have the level for surface, dry points NaN.
    s = sim.surface_at([[1.0], [2.5], [3.6]])
    assert s[0] == pytest.approx(0.2) and s[1] == pytest.approx(0.2) and np.isnan(s[2])
    d = sim.diagnostics()
    volume = np.sum(p["volume"])
    assert d["potential"] == pytest.approx(G * np.sum(p["volume"] * (0.5 * p["depth"] + p["bed"])))
    assert d["wave_energy"] < 1e-20 * volume
    sim.run(until=0.5)
    path = tmp_path / "beach.ckpt"
    sim.save(path)
    for resumed in (ss.Simulation.load(path), ss.Simulation.load(path, scene=scene)):
        resumed.run(until=1.0)
        sim2 = ss.Simulation.load(path)
        assert resumed.scene.level == 0.2
        sim2.run(until=1.0)
        assert np.array_equal(resumed.particles()["position"], sim2.particles()["position"])
    sim.run(until=1.0)
    assert np.array_equal(sim.particles()["position"], resumed.particles()["position"])


def test_a_2d_bathymetry_raster_is_read_as_gis_rasters_are():
    x, y = np.linspace(0.0, 4.0, 9), np.linspace(2.0, 0.0, 5)  # y descending, north up
    z = 0.1 * x[None, :] + 0.05 * y[:, None]
    raster = ss.Bathymetry(x=x, y=y, elevation=z)
    pts = np.array([[1.3, 0.7], [3.9, 1.9]])
    assert np.allclose(raster.at(pts), 0.1 * pts[:, 0] + 0.05 * pts[:, 1])
    xr = pytest.importorskip("xarray")
    da = xr.DataArray(z, coords={"y": y, "x": x}, dims=("y", "x"))
    assert np.allclose(ss.Bathymetry.from_dataarray(da).at(pts), raster.at(pts))


@pytest.mark.parametrize("kwargs, match", [
    (dict(bed=lambda p: np.full(len(p), np.nan), level=1.0), "not finite"),
    (dict(bed=ss.Bathymetry(x=np.linspace(0, 2, 5), elevation=np.zeros(5)), level=1.0),
     "extend the raster"),
    (dict(bed=lambda p: p[:, 0], level=-1.0), "no water"),
    (dict(bed=0.0, level=1.0, friction=ss.Manning(0.02), depth=1.0), "either `depth`"),
    (dict(level=1.0), "give `bed` too"),
    (dict(bed=0.0, level=1.0, boundaries={"x+": ss.AbsorbingLayer(width=1.0)},
          eta=None), None),
])
def test_bad_beds_are_refused_up_front_with_the_fix(kwargs, match):
    make = lambda: ss.Simulation(ss.Scene(lo=(0.0,), hi=(4.0,), dx=0.1, **kwargs))
    if match is None:  # a flat bed under a layer is fine
        make().run(until=0.1)
        return
    with pytest.raises(ValueError, match=match):
        make()


def test_negative_roughness_and_a_layer_on_dry_ground_are_refused():
    with pytest.raises(ValueError, match=">= 0"):
        ss.Manning(-0.01)
    with pytest.raises(ValueError, match="inner edge is dry"):
        ss.Simulation(ss.Scene(lo=(0.0,), hi=(4.0,), dx=0.1, bed=lambda p: 0.5 * p[:, 0] - 1.0,
                               level=0.0, boundaries={"x+": ss.AbsorbingLayer(width=1.0)}))
    with pytest.raises(ValueError, match="riemann"):
        ss.Simulation(ss.Scene(lo=(0.0,), hi=(4.0,), dx=0.1, bed=lambda p: 0.01 * p[:, 0],
                               level=1.0), formulation="continuity")


def test_a_scene_file_holds_the_bed_level_and_friction(tmp_path):
    text = """
[scene]
lo = [0.0]
hi = [4.0]
dx = 0.1
level = 0.2
bed = {shape = "linear", value = 0.0, gradient = [0.1]}
friction = {manning = 0.02}
"""
    scene = ss.Scene.from_toml(text)
    assert scene.level == 0.2 and isinstance(scene.friction, ss.Manning)
    again = ss.Scene.from_toml(scene.to_toml())
    assert np.array_equal(again.initial_state()["depth"], scene.initial_state()["depth"])
    # A raster from a NetCDF file, relative to the scene file's folder.
    xr = pytest.importorskip("xarray")
    pytest.importorskip("netCDF4")
    x = np.linspace(0.0, 4.0, 41)
    xr.Dataset({"z": ("x", 0.1 * x)}, coords={"x": x}).to_netcdf(tmp_path / "dem.nc")
    path = tmp_path / "beach.toml"
    path.write_text(text.replace('bed = {shape = "linear", value = 0.0, gradient = [0.1]}',
                                 'bed = {file = "dem.nc", variable = "z"}'))
    from_file = ss.Scene.from_toml(path)
    assert np.allclose(from_file.initial_state()["depth"], scene.initial_state()["depth"])
    with pytest.raises(ss.SceneFileError, match="variable"):
        ss.Scene.from_toml(text.replace('bed = {shape = "linear", value = 0.0, gradient = [0.1]}',
                                        'bed = {file = "dem.nc"}'))


def test_the_run_file_carries_the_bed_and_the_surface_above_the_level(tmp_path):
    xr = pytest.importorskip("xarray")
    pytest.importorskip("netCDF4")
    scene = ss.Scene(lo=(0.0,), hi=(4.0,), dx=0.1, bed=ss.shape("linear", value=0.0,
                     gradient=[0.1]), level=0.2)
    sim = ss.Simulation(scene)
    sim.run(until=0.2, output=tmp_path / "run.nc")
    with xr.open_dataset(tmp_path / "run.nc") as ds:
        assert np.allclose(ds["bed"].isel(time=-1), sim.particles()["bed"])
        assert float(np.max(np.abs(ds["eta"].isel(time=-1)))) < 1e-12


@pytest.mark.parametrize("ratio", [0.019, 0.01])
def test_a_solitary_wave_runs_up_a_plane_beach_as_synolakis_law(ratio):
    """NTHMP benchmark 1 (Synolakis 1987): a solitary wave of H/d = 0.019 and one lower (both
    below breaking, H/d < 0.818 cot(beta)^(-10/9) = 0.030) on a 1:19.85 beach. The runup,
    the bed's height at the farthest the water reaches, within 5 % of R/d = 2.831
    sqrt(cot beta) (H/d)^(5/4), at dx = 0.025 (40 particles over the depth).

    The runup converges with dx to the grid solution of the same equations (tests/fv1d.py,
    0.0918 m for H/d = 0.019): -9.1, -3.4, -1.0 % at dx = 0.05, 0.025, 0.0125 (-6.2, -0.4,
    +2.2 % of the law). The swash's thin tip is what the coarse spacing misses, since the free
    edge pushes only where the ground beyond it lies below its surface (docs/coast.md)."""
    d, cot = 1.0, 19.85
    height = ratio * d
    gamma = math.sqrt(3 * height / (4 * d**3))
    centre = -math.acosh(math.sqrt(20.0)) / gamma
    c = math.sqrt(G * (d + height))
    eta = lambda p: height / np.cosh(gamma * (p[:, 0] - centre)) ** 2
    scene = ss.Scene(lo=(centre - 25.0,), hi=(cot * (d + 0.25),), dx=0.025,
                     bed=lambda p: -d + np.maximum(0.0, p[:, 0] / cot), level=0.0, eta=eta,
                     velocity=lambda p: (c * eta(p) / (d + eta(p)))[:, None])
    sim = ss.Simulation(scene)
    runup = -d
    while sim.time < 22.0:
        sim.run(until=sim.time + 0.05)
        p = sim.particles()
        runup = max(runup, float(p["bed"][np.argmax(p["position"][:, 0])]))
    law = 2.831 * math.sqrt(cot) * ratio**1.25 * d
    assert abs(runup / law - 1.0) <= 0.05, (runup, law)


@pytest.mark.slow
def test_thackers_radial_oscillation_keeps_its_surface_and_shoreline_in_2d():
    """The curved-surface oscillation in a paraboloid over three periods (SWASHES: a = 1 m,
    h0 = 0.1 m, r0 = 0.8 m): mean |surface error| along a ray <= 2 % of the amplitude (issue
    15), shoreline within 2 dx, volume exact. Measured 9.8, 2.7, 0.68 % at dx = 0.05, 0.025,
    0.0125 (order 1.8 then 2.0), the shoreline within 1.79, 1.25, 1.00 dx; the test runs
    dx = 0.025 / sqrt(2), the coarsest spacing second order puts under 2 % with a margin
    (measured 1.24 %, shoreline 1.10 dx), at a third of dx 0.0125's cost. (With the free
    edge pushed by the shock sensor as well, before 2026-12-24: 3.2 and 0.93 % at dx = 0.05
    and 0.025, but a beach gained energy at every runup; docs/coast.md.)"""
    a, h0, r0, dx = 1.0, 0.1, 0.8, 0.025 / math.sqrt(2.0)
    omega = math.sqrt(8 * G * h0) / a
    period = 2 * math.pi / omega
    radial = lambda r, t: ss.analysis.thacker_radial(r, t, a, h0, r0)
    scene = ss.Scene(lo=(-2.0, -2.0), hi=(2.0, 2.0), dx=dx,
                     bed=lambda p: h0 * ((p[:, 0] ** 2 + p[:, 1] ** 2) / a**2 - 1.0), level=0.0,
                     eta=lambda p: radial(np.hypot(p[:, 0], p[:, 1]), 0.0)[0])
    sim = ss.Simulation(scene)
    volume = sim.diagnostics()["volume"]
    centre = [radial(np.zeros(1), t)[0][0] for t in np.linspace(0.0, period, 64)]
    amplitude = 0.5 * (max(centre) - min(centre))
    errors, shore = [], []
    for t in np.linspace(period / 8, 3 * period, 12):
        sim.run(until=t)
        rs = radial(np.zeros(1), t)[2]
        r = np.linspace(0.0, rs - 2 * dx, 100)
        errors.append(np.nanmean(np.abs(sim.surface_at(np.c_[r, np.zeros_like(r)]) - radial(r, t)[0])))
        x = sim.particles()["position"]
        shore.append(abs(np.hypot(x[:, 0], x[:, 1]).max() - rs))
    assert np.mean(errors) <= 0.02 * amplitude
    assert max(shore) <= 2 * dx
    assert sim.diagnostics()["volume"] == pytest.approx(volume, rel=1e-14)


def test_a_layer_over_a_deepening_bed_absorbs_and_keeps_a_lake_at_rest():
    """Over a bed each layer particle relaxes to its own still depth (level - bed), its sigma
    scaled by its wave speed. 1D: a pulse runs offshore into a layer over a 1:50 slope; the
    layered run against the same bed in a domain long enough that nothing returns (measured
    0.21 % of the amplitude after the pulse left; over a flat bed the layer leaves 0.016 %).
    2D: a lake at rest over a bed that varies inside every layer stays at rest."""
    bed = lambda p: -1.0 - 0.02 * np.maximum(0.0, p[:, 0] - 10.0)
    eta = lambda p: 1e-3 * np.exp(-((p[:, 0] - 8.0) / 1.0) ** 2)
    layered = ss.Simulation(ss.Scene(lo=(0.0,), hi=(20.0,), dx=0.05, bed=bed, level=0.0, eta=eta,
                                     boundaries={"x+": ss.AbsorbingLayer(width=4.0)}))
    unbounded = ss.Simulation(ss.Scene(lo=(0.0,), hi=(60.0,), dx=0.05, bed=bed, level=0.0,
                                       eta=eta))
    xs = np.linspace(0.5, 19.5, 300)[:, None]
    for sim in (layered, unbounded):
        sim.run(until=9.0)
    assert np.nanmax(np.abs(layered.surface_at(xs) - unbounded.surface_at(xs))) <= 0.005 * 1e-3
    bed2 = lambda p: -1.0 + 0.2 * np.sin(p[:, 0]) * np.cos(0.7 * p[:, 1])
    lake = ss.Simulation(ss.Scene(lo=(0.0, 0.0), hi=(4.0, 4.0), dx=0.2, bed=bed2, level=0.0,
                                  boundaries={s: ss.AbsorbingLayer(width=1.0)
                                              for s in ("x-", "x+", "y-", "y+")}))
    lake.run(steps=2000)
    assert _max_speed(lake) < 1e-10


def _beach_basin(dim, dx, amplitude=0.01):
    """A closed basin 16 m long, 0.5 m deep, with a 1:10 beach from x = 8 m (the still
    shoreline at 13 m) and a Gaussian hump of `amplitude` at x = 3 m; in 2D a strip 0.4 m
    wide, periodic across."""
    hump = lambda p: amplitude * np.exp(-((p[:, 0] - 3.0) / 1.0) ** 2)  # noqa: E731
    bed = lambda p: np.maximum(0.0, (p[:, 0] - 8.0) / 10.0)  # noqa: E731
    sides = {"x-": "wall", "x+": "wall"}
    lo, hi = (0.0,), (16.0,)
    if dim == 2:
        lo, hi = (0.0, 0.0), (16.0, 0.4)
        sides.update({"y-": "periodic", "y+": "periodic"})
    return ss.Scene(lo=lo, hi=hi, dx=dx, bed=bed, level=0.5, eta=hump, boundaries=sides)


@pytest.mark.slow
@pytest.mark.parametrize("dim, dx, until", [(1, 0.02, 120.0), (2, 0.04, 40.0)])
def test_a_wave_in_a_closed_basin_with_a_beach_never_gains_energy(dim, dx, until):
    """No layers, no forcing: the hump's waves run up and down the beach for 120 s in 1D
    (about 20 crossings; 40 s in 2D). The total energy of a closed basin may only fall
    (sampled every 5 s), and the wave energy is below its start at the end.

    The wave energy, a quadratic form in the surface's rise above the level, is no invariant
    while water stands above the still shoreline (the grid reference of tests/fv1d.py reaches
    1.89x its start during the first runup), so only the end is bounded. Measured
    (bench/shoreline_energy.py): total energy -1.5e-4 at 20 s and -3.3e-4 at 120 s against
    the grid's -0.7e-4 and -1.4e-4 (the swash dissipates twice as much); wave energy 0.47 of
    its start at 120 s (grid 0.78). Until 2026-12-24 the free edge's push acted by the shock
    sensor too, and the swash gained energy: 2.6x by 60 s and 182x by 120 s at dx 0.02, faster
    as dx fell (docs/coast.md, "Energy at a moving shoreline")."""
    sim = ss.Simulation(_beach_basin(dim, dx))
    start = sim.diagnostics()
    for t in np.arange(5.0, until + 1e-9, 5.0):
        sim.run(until=float(t))
        assert sim.diagnostics()["energy"] <= start["energy"], t
    assert sim.diagnostics()["wave_energy"] <= start["wave_energy"]


@pytest.mark.parametrize("dim", [1, 2])
@pytest.mark.parametrize("packing, risen", [(2.0, 2.0 / 1.25), (1.2, 1.0)])
def test_water_packed_into_overlapping_particles_shows_in_their_depth(dim, packing, risen):
    """Particles on a lattice over a flat bed (walls all round) whose areas are `packing`
    times the lattice's: their water stands `packing` times deeper than their depth says, and
    their concentration C = sum_j V_j W_ij is `packing` everywhere (the wall images fill the
    edges). The overlap relaxation raises the depth to A C / 1.25 wherever C exceeds 1.25
    (docs/coast.md, "Water the swash packs"), exponentially at the rate 0.1 c / h (at least
    3.8 /s here, h = 1.3 area^(1/D)): 4 s is 15 e-foldings, so the depth is at its target
    but for the lattice sum's own error (C = packing (1 + O(1e-3)) on a lattice), within
    1 %. At C = 1.2 (within the tolerance a jittered lattice needs) nothing changes, to the
    bit. Uniform, nothing moves; the water is exact. Without the relaxation the packed box
    stayed at its depth: the swash's packed front hid its water that way (the next test)."""
    dx, depth, n = 0.01, 0.1, 16
    lattice = np.stack(np.meshgrid(*[np.arange(n)] * dim, indexing="ij"), -1).reshape(-1, dim)
    p = (lattice + 0.5) * dx
    scene = ss.Scene.from_particles((0.0,) * dim, (n * dx,) * dim, p,
                                    depth=np.full(len(p), depth), area=packing * dx**dim,
                                    bed=0.0, level=depth)
    sim = ss.Simulation(scene)
    volume = sim.diagnostics()["volume"]
    sim.run(until=4.0)
    parts = sim.particles()
    if risen == 1.0:
        assert np.all(parts["depth"] == depth)
    assert np.allclose(parts["depth"], risen * depth, rtol=1e-2, atol=0.0), \
        (parts["depth"].min(), parts["depth"].max())
    assert np.max(np.abs(parts["velocity"])) < 1e-10
    assert sim.diagnostics()["volume"] == pytest.approx(volume, rel=1e-14)


@pytest.mark.slow
def test_regular_breaking_waves_keep_their_swash_on_a_beach_as_the_grid_reference():
    """Regular waves a = 5 cm, T = 3 s (a/H = 0.1) from a maker at x- onto a 1:10 beach
    (still shoreline at 13 m, a wall at 14 m within the runup's reach), 1D at dx 0.02, for
    50 s (17 periods): the water above x = 12.5 m (the swash zone), averaged over each 10 s
    window from 20 s on, within a factor 1.5 of the grid reference's (tests/fv1d.py at dx
    0.02 on the same flume, its left end a characteristic boundary sending in the maker's
    target wave: 0.028-0.031 m^2). The swash lens there is 2-3 particles deep (5 cm at
    dx 0.02), so first-order errors in its thickness are of the order of dx over its depth,
    40 %; the factor 1.5 bounds them. Measured (bench/runup_flume_1d.py --end 14): 0.82-1.23
    over 120 s (0.91-1.28 with the wall at 16 m, out of reach). Without the overlap
    relaxation the front's particles packed (their concentration 4-6 by 60 s), the front
    stood as a cliff, and the swash zone held 0.13 of the reference's water at 40-50 s and
    none from 70 s; while wall images stood on their particles' bed, a film left at the wall
    could not drain and the run diverged at 28.5 s."""
    import fv1d

    amplitude, period, depth, end = 0.05, 3.0, 0.5, 14.0
    bed = lambda x: np.maximum(0.0, (x - 8.0) / 10.0)
    wave = ss.RegularWave(amplitude=amplitude, period=period)
    scene = ss.Scene(lo=(0.0,), hi=(end,), dx=0.02, bed=lambda q: bed(q[:, 0]), level=depth,
                     boundaries={"x-": ss.AbsorbingLayer(width=4.0, incident=wave),
                                 "x+": "wall"})
    sim = ss.Simulation(scene)
    times = np.arange(0.1, 50.0 + 1e-9, 0.1)
    swash = []
    for t in times:
        sim.run(until=float(t))
        p = sim.particles()
        swash.append(p["volume"][p["position"][:, 0] > 12.5].sum())
    c, w, ramp = math.sqrt(G * depth), 2 * math.pi / period, 2 * period

    def inflow(t):
        eta = amplitude * math.cos(w * t) * (1.0 if t >= ramp else
                                             0.5 * (1 - math.cos(math.pi * t / ramp)))
        return depth + eta, c * eta / depth

    grid = []
    fv1d.solve((0.0, end, 800), bed, lambda x: np.maximum(0.0, depth - bed(x)), None, 50.0,
               inflow=inflow, callback=lambda t, s: grid.append(
                   (t, s.h[s.x > 12.5].sum() * s.dx)))
    grid = np.array(grid)
    swash = np.array(swash)
    for lo in (20.0, 30.0, 40.0):
        ours = swash[(times >= lo) & (times < lo + 10.0)].mean()
        ref = grid[(grid[:, 0] >= lo) & (grid[:, 0] < lo + 10.0), 1].mean()
        assert 1 / 1.5 <= ours / ref <= 1.5, (lo, ours, ref)
