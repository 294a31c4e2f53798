"""The reprs say what an object is (issue 9, item 3): each shows the object's own values, read
here from its properties (not literals), so a repr that prints a constant, a stale field or
another object's value fails."""

import armctl

Q0 = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0]


def test_arm_repr_names_the_model_and_its_joints():
    # Catches a repr with the default `<armctl.Arm object at 0x...>`, a hard-coded dof, or the
    # name of another model (each model below has its own name), and a name not quoted as
    # Python quotes it.
    for make in (armctl.Arm.vicarm, armctl.Arm.puma560, armctl.Arm.stanford):
        arm = make()
        assert repr(arm) == f"Arm({arm.name!r}, dof={arm.dof})"


def test_plant_repr_shows_arm_dof_period_and_time():
    # Catches a repr that shows the time at construction instead of the current one (it is read
    # after three steps), `dt` of the default instead of the one given, or no arm name.
    arm = armctl.Arm.puma560()
    # two sub-steps: at one, a 2 ms period is too long for the default end stop (50 Hz)
    plant = armctl.Plant(arm, dt=2e-3, q0=Q0, substeps=2)
    for _ in range(3):
        plant.step([0.0] * arm.dof)
    r = repr(plant)
    assert r == f"Plant(arm={arm.name!r}, dof={plant.dof}, dt={2e-3!r}, t={plant.t!r})", r
    assert plant.t > 0 and repr(plant.t) in r


def test_snapshot_repr_shows_its_time():
    # Catches a snapshot repr that reads the plant's time now instead of the snapshot's own.
    plant = armctl.Plant(armctl.Arm.vicarm(), q0=Q0)
    plant.step([0.0] * plant.dof)
    snap = plant.snapshot()
    plant.step([0.0] * plant.dof)
    assert repr(snap) == f"PlantSnapshot(t={snap.t!r})" and snap.t != plant.t


def test_planner_repr_is_the_call_that_makes_it():
    # Catches a repr that prints the default options whatever was given, swaps sync and shape,
    # or prints Rust's spelling (`true`, `Exact`) instead of Python's.
    for kw in ({}, dict(sync="exact", shape="trapezoid", daring_fraction=0.5, reject_illogical=False, forbid_overspeed=True)):
        p = armctl.Planner(**kw)
        r = repr(p)
        again = eval(r, {"Planner": armctl.Planner})
        assert repr(again) == r
        for k, v in kw.items():
            assert f"{k}={v!r}" in r, (k, r)
    assert repr(armctl.Planner()) == (
        "Planner(sync='paper', shape='spread', daring_fraction=0.8, reject_illogical=True, forbid_overspeed=False)"
    )


def test_trajectory_repr_shows_dof_and_duration():
    # Catches a repr with a stale or rounded duration (compared with the property, as Python
    # writes the float), or the dof of something else.
    t = armctl.plan([0.0, 0.0, 0.0], [0.0] * 3, [0.2, -0.1, 0.15], [0.0] * 3, [1.0] * 3, [2.0] * 3)
    assert repr(t) == f"Trajectory(dof={t.dof}, duration={t.duration!r})"
