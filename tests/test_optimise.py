"""sbhm optimise against closed forms (docs/design-study.md): a rigid mass on a
constant-load absorber hit by a velocity step, the Pareto front of two objectives of one
variable, constraints honoured by the re-simulated best design, infeasible problems,
determinism for a seed. (Kill and resume, the command line and Dask: test_optimise_cli.py.)

The set-up: a mass m = 80 kg on a crush absorber (elastic 1e9 N/m, stroke 1 m, so it never
bottoms here) whose base steps to V = 5 m/s in tau = 0.2 ms and then keeps V. After the
step the base does not accelerate, so in its frame the mass decelerates at
(F - m g)/m while the absorber crushes at F: it stops within S when
F >= m (V^2 / (2 S) + g). The lowest such load is the optimum, F* = m (V^2/(2 S) + g)
= 10 784.5 N for S = 0.1 m: the form with gravity is the right one for this set-up. (Under
the upthrow the base is in ballistic flight after the throw, accelerating at -g with the
mass, and the weight term drops out: F* = m V^2 / (2 S); tested below too.) The finite
rise moves the optimum: rigid-plastic crushing from t = 0 gives S = V^2/(2 a) - V tau / 2,
a = F/m - g, so F*_tau = m (V^2 / (2 S + V tau) + g) = 10 734.8 N, and the elastic phase
adds a little more; a bisection with the simulator on the stroke gives the exact optimum
of the simulated problem.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

import sbhm
from sbhm import CrushAbsorber, Element, InputError, Model, Node, Section
from sbhm.model import GRAVITY
from sbhm.optimise.driver import run_optimisation
from sbhm.optimise.results import infeasibility, optimum
from sbhm.optimise.spec import read_problem

M, V, S, TAU, K = 80.0, 5.0, 0.1, 2e-4, 1.0e9


def mass_model(force: float = 5000.0) -> Model:
    law = CrushAbsorber(K, force, 1.0, 1.0e8, 0.0)
    return Model("mass-on-absorber", (Node("mass", M),), (Element("absorber", "base", "mass", law),),
                 (Section("absorber", ("absorber",)),))


def write_problem(folder: Path, optimise: str, *, excitation: str | None = None, name: str = "p.toml") -> Path:
    """A study file on the mass model with the velocity step (or ``excitation``)."""
    mass_model().save(folder / "mass.json")
    (folder / "step.csv").write_text(f"time [s],v [m/s]\n0,0\n{TAU},{V}\n1,{V}\n")
    exc = excitation or 'kind = "csv"\nfile = "step.csv"\nquantity = "velocity"'
    path = folder / name
    path.write_text(f'[study]\nname = "closed-form"\nduration = 0.3\n[model]\nfile = "mass.json"\n[excitation]\n{exc}\n'
                    f'[outputs]\ncriteria = false\n{optimise}')
    return path


LOAD = '''[optimise]
minimise = "absorber.max_compression_N"
subject_to = ["absorber.max_compression_m <= 0.1"]
generations = 40
population = 10
tol = 1e-5
seed = 1
[optimise.variables]
"elements.absorber.law.crush_force" = { low = 1000.0, high = 20000.0 }
'''


def stroke(force: float, excitation: sbhm.Excitation) -> float:
    res = sbhm.simulate(mass_model(force), excitation, duration=0.3, output_dt=None)
    return res.deflection_ranges()["absorber"].max_compression_m


@pytest.fixture(scope="module")
def step_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("step")
    problem = read_problem(write_problem(folder, LOAD))
    return problem, run_optimisation(problem, folder / "out")


def test_constant_load_optimum_against_the_closed_form_and_a_bisection(step_run):
    problem, outcome = step_run
    best = optimum(outcome)["best"]
    assert best["feasible"]
    f_opt = best["variables"]["elements.absorber.law.crush_force"]
    closed = M * (V**2 / (2 * S) + GRAVITY)  # 10 784.5 N
    # the tolerance: 1 % of the closed form (the finite rise moves it by 0.46 %)
    assert f_opt == pytest.approx(closed, rel=0.01)
    # the finite-rise correction, rigid-plastic: 10 734.8 N
    rise = M * (V**2 / (2 * S + V * TAU) + GRAVITY)
    exc = sbhm.velocity_table([0.0, TAU, 1.0], [0.0, V, V])
    bisected = brentq(lambda f: stroke(f, exc) - S, 8000.0, 14000.0, xtol=0.01)
    # the simulator's optimum lies 0.09 % above the rigid-plastic one (the elastic phase
    # of 1e9 N/m during the 0.2 ms rise); 0.2 % allows for it
    assert bisected == pytest.approx(rise, rel=2e-3)
    assert abs(bisected - closed) / closed > 2e-3  # the correction is real, and ...
    # ... the optimiser finds the simulated optimum to 0.1 % (DE's tol 1e-5 on the load)
    assert f_opt == pytest.approx(bisected, rel=1e-3)
    # the objective is the peak force, which is the crush load itself (no damping)
    assert best["objective"] == pytest.approx(f_opt, rel=1e-9)


def test_constraints_honoured_by_the_re_simulated_best_design(step_run):
    problem, outcome = step_run
    best = optimum(outcome)["best"]
    f_opt = best["variables"]["elements.absorber.law.crush_force"]
    got = stroke(f_opt, sbhm.velocity_table([0.0, TAU, 1.0], [0.0, V, V]))
    (expr, c), = best["constraints"].items()
    assert expr == "absorber.max_compression_m <= 0.1"
    assert c["satisfied"] and got <= S
    # the batch and a single simulate of the same model agree (both are Model runs)
    assert c["value"] == pytest.approx(got, rel=1e-9)
    # the best design is tight: 1 % less load would break the constraint
    assert stroke(0.99 * f_opt, sbhm.velocity_table([0.0, TAU, 1.0], [0.0, V, V])) > S


def test_upthrow_drops_the_weight_term(tmp_path):
    # in ballistic flight the base accelerates at -g with the mass: F* = m V^2 / (2 S)
    exc = f'kind = "upthrow"\npeak_velocity = {V}\nrise_time = {TAU}\nflight_time = 0.45'
    problem = read_problem(write_problem(tmp_path, LOAD, excitation=exc))
    outcome = run_optimisation(problem, tmp_path / "out")
    f_opt = optimum(outcome)["best"]["variables"]["elements.absorber.law.crush_force"]
    assert f_opt == pytest.approx(M * V**2 / (2 * S), rel=0.01)  # 10 000 N
    assert abs(f_opt - M * (V**2 / (2 * S) + GRAVITY)) / f_opt > 0.05  # not the form with g

    # finite rise, rigid-plastic: w = V - (b - g) tau after the throw, S = w tau / 2 + w^2 / (2 b)
    def s_of(b: float) -> float:
        w = V - (b - GRAVITY) * TAU
        return 0.5 * w * TAU + w * w / (2 * b)

    rise = M * brentq(lambda b: s_of(b) - S, 10.0, 1000.0)
    up = sbhm.upthrow(peak_velocity=V, rise_time=TAU, flight_time=0.45)
    bisected = brentq(lambda f: stroke(f, up) - S, 8000.0, 12000.0, xtol=0.01)
    assert bisected == pytest.approx(rise, rel=2e-3)
    assert f_opt == pytest.approx(bisected, rel=1e-3)


def test_known_pareto_front_of_two_objectives_of_one_variable(tmp_path):
    # peak force F and stroke d(F) of the same absorber: every load is a trade-off, so the
    # front is the whole curve d(F) = V^2 / (2 (F/m - g)) - V tau / 2 + F / k (rigid-plastic
    # with the finite rise, plus the elastic deflection at the crush load)
    text = LOAD.replace('minimise = "absorber.max_compression_N"',
                        'minimise = ["absorber.max_compression_N", "absorber.max_compression_m"]')
    text = text.replace('subject_to = ["absorber.max_compression_m <= 0.1"]\n', "")
    text = text.replace("generations = 40\npopulation = 10", "generations = 12\npopulation = 16")
    text = text.replace("low = 1000.0, high = 20000.0", "low = 4000.0, high = 16000.0")
    problem = read_problem(write_problem(tmp_path, text))
    assert problem.method == "nsga2"
    outcome = run_optimisation(problem, tmp_path / "out")
    front = [outcome.archive.scores[d].objectives for d in outcome.pareto]
    forces = np.array([f[0] for f in front])
    strokes = np.array([f[1] for f in front])
    assert len(front) >= 12
    expected = V**2 / (2 * (forces / M - GRAVITY)) - V * TAU / 2 + forces / K
    # within 0.5 % of the closed form (the elastic phase during the rise, as above)
    np.testing.assert_allclose(strokes, expected, rtol=5e-3)
    # the front spans most of the load range and is a trade-off: stroke falls as load rises
    assert forces.min() < 5500.0 and forces.max() > 14000.0
    order = np.argsort(forces)
    assert np.all(np.diff(strokes[order]) < 0)
    # no feasible design evaluated dominates a front design
    F = np.array([outcome.archive.scores[d].objectives for d in outcome.archive.feasible()])
    for f in front:
        assert not np.any(np.all(F <= f, axis=1) & np.any(F < f, axis=1))


def test_infeasible_problem_says_which_constraint_and_by_how_much(tmp_path):
    # loads up to 5 kN cannot stop 80 kg from 5 m/s within 0.1 m
    problem = read_problem(write_problem(tmp_path, LOAD.replace("high = 20000.0", "high = 5000.0").replace(
        "generations = 40", "generations = 5")))
    outcome = run_optimisation(problem, tmp_path / "out")
    best = optimum(outcome)["best"]
    assert not best["feasible"]
    c = best["constraints"]["absorber.max_compression_m <= 0.1"]
    assert not c["satisfied"]
    # the least violating design is the strongest load tried; its stroke from the simulator
    f = best["variables"]["elements.absorber.law.crush_force"]
    got = stroke(f, sbhm.velocity_table([0.0, TAU, 1.0], [0.0, V, V]))
    assert c["value"] == pytest.approx(got, rel=1e-9) and got > 0.2
    message = infeasibility(outcome)
    assert message is not None
    assert "absorber.max_compression_m <= 0.1 could not be met" in message
    assert f"reaches {got:.4g} m, {got - 0.1:.4g} m above the bound" in message


def test_same_seed_same_result(tmp_path):
    text = LOAD.replace("generations = 40", "generations = 6")
    a = run_optimisation(read_problem(write_problem(tmp_path, text)), tmp_path / "a")
    b = run_optimisation(read_problem(write_problem(tmp_path, text)), tmp_path / "b")
    assert optimum(a) == optimum(b)
    assert np.array_equal(np.array(a.archive.x), np.array(b.archive.x))
    c = run_optimisation(read_problem(write_problem(tmp_path, text.replace("seed = 1", "seed = 2"), name="q.toml")),
                         tmp_path / "c")
    assert not np.array_equal(np.array(a.archive.x[:10]), np.array(c.archive.x[:10]))


@pytest.mark.parametrize(
    "change, message",
    [
        (("minimise = \"absorber.max_compression_N\"", "minimise = \"absorber.peak\""), "unknown result column 'absorber.peak'"),
        (("<= 0.1", "<< 0.1"), "is not a constraint"),
        (("low = 1000.0, high = 20000.0", "low = 3000.0, high = 2000.0"), "needs finite low < high"),
        (("\"elements.absorber.law.crush_force\"", "\"elements.nothing.law.crush_force\""), "has no element 'nothing'"),
        (("generations = 40", "generations = 0"), "generations: must be an integer >= 1"),
        (("seed = 1", "seed = 1\nmethod = \"nsga2\""), "nsga2 finds the Pareto front of two or more objectives"),
        (("seed = 1", "seed = 1\nspeed = 3"), "optimise.speed: unknown key"),
        (("low = 1000.0,", "low = 1000.0, per_occupant = true,"), "needs [occupants]"),
    ],
)
def test_bad_optimise_tables_are_refused_with_the_key_and_line(tmp_path, change, message):
    path = write_problem(tmp_path, LOAD.replace(*change))
    with pytest.raises(InputError) as err:
        read_problem(path)
    text = str(err.value)
    assert message in text
    assert text.startswith("study file p.toml line ")


def test_a_study_file_without_optimise_is_refused(tmp_path):
    path = write_problem(tmp_path, "")
    with pytest.raises(InputError, match=r"has no \[optimise\] table"):
        read_problem(path)


def test_per_occupant_rules_set_the_number_per_occupant(tmp_path):
    from sbhm.optimise.evaluate import Evaluator

    path = tmp_path / "occ.toml"
    path.write_text('''[study]
name = "adaptive"
duration = 0.2
[model]
name = "sbhm"
[occupants]
presets = ["5F", "95M"]
[excitation]
kind = "upthrow"
peak_velocity = 5.0
[optimise]
minimise = "lumbar.max_compression_N"
[optimise.variables]
"elements.seat_base.law.damping" = { low = 10.0, high = 40.0, per_occupant = "supported_mass" }
"nodes.seat.mass" = { low = 10.0, high = 14.0, per_occupant = true }
''')
    problem = read_problem(path)
    assert [v.name for v in problem.variables] == ["elements.seat_base.law.damping", "nodes.seat.mass@5F", "nodes.seat.mass@95M"]
    ev = Evaluator(problem)
    x = np.array([20.0, 11.0, 13.0])
    for s, label in enumerate(("5F", "95M")):
        model = ev.model(x, s)
        # supported mass: the seat_base element's static force over g (seat + the seated
        # body) in the model with its own values (the baseline here), not the design's
        own = ev.model(None, s)
        eq = sbhm.static_equilibrium(own)
        names = own.node_names
        el = own.element("seat_base")
        static = el.force(float(eq.u[names.index(el.lower)] - eq.u[names.index(el.upper)]), 0.0)
        assert static / GRAVITY == pytest.approx(sum(n.mass for n in own.nodes), rel=1e-9)
        assert model.element("seat_base").law.damping == pytest.approx(20.0 * static / GRAVITY, rel=1e-9)
        assert model.node("seat").mass == (11.0 if label == "5F" else 13.0)
    # the 95M carries more on the seat than the 5F
    assert ev.model(x, 1).element("seat_base").law.damping > 1.5 * ev.model(x, 0).element("seat_base").law.damping
    assert math.isfinite(ev.supported_mass(("5F",), "seat_base"))


def test_run_folder_refuses_a_changed_file(tmp_path):
    text = LOAD.replace("generations = 40", "generations = 2")
    path = write_problem(tmp_path, text)
    run_optimisation(read_problem(path), tmp_path / "out")
    path.write_text(path.read_text().replace("seed = 1", "seed = 3"))
    with pytest.raises(InputError, match="the study file changed"):
        run_optimisation(read_problem(path), tmp_path / "out")
    assert json.loads((tmp_path / "out" / "manifest.json").read_text())["kind"] == "optimise"


def test_tied_table_points_are_set_so_the_table_stays_valid():
    # the example's two-stage table is (4000, 4000, 8000, 8000) N; setting a stage above the
    # other stage's old value must not be refused half-way (points rise from the last one,
    # fall from the first)
    from sbhm.optimise.evaluate import Evaluator
    from sbhm.studies.spec import read_study_file

    root = Path(__file__).resolve().parents[1] / "examples"
    assert read_study_file(root / "absorber_two_stage.toml").model.element("seat_base").law.crush_force == (
        4000.0, 4000.0, 8000.0, 8000.0)  # a study reads the file too: [optimise] is left to sbhm optimise
    ev = Evaluator(read_problem(root / "absorber_two_stage.toml"))
    for f1, f2 in ((9000.0, 12000.0), (1000.0, 2000.0), (9000.0, 9000.0), (2000.0, 3000.0)):
        law = ev.model(np.array([f1, f2]), 0).element("seat_base").law
        assert law.crush_force == (f1, f1, f2, f2)
    with pytest.raises(InputError, match="must not fall below"):
        ev.model(np.array([9000.0, 4000.0]), 0)
    frame = ev.run(np.array([[9000.0, 4000.0]]))
    assert frame["status"].str.startswith("invalid design: ").all()
