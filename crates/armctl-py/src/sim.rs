//! Python bindings of `armctl::sim`: the `Plant` class.

use crate::arm::Arm;
use crate::convert::{self, Expect};
use crate::errors::{self, guard, Domain};
use armctl::arm::Payload;
use armctl::sim::{
    Plant as CorePlant, PlantConfig, PlantSnapshot as CoreSnapshot, SensorSide, SimError, WaterTank,
};
use armctl::MAX_DOF;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn err(py: Python<'_>, e: SimError) -> PyErr {
    errors::sim(py, e)
}

/// Inertia about the centre of mass (kg·m²) given as six components `(Ixx, Iyy, Izz, Ixy,
/// Iyz, Ixz)` or as a symmetric 3×3 matrix; zero when not given.
fn inertia_from(obj: Option<&Bound<'_, PyAny>>) -> PyResult<[f64; 6]> {
    match obj {
        Some(o) if !o.is_none() => convert::inertia(o, "inertia", Domain::Model),
        _ => Ok([0.0; 6]),
    }
}

/// A payload `(mass kg, com (3,) m, inertia)`.
pub(crate) fn payload_tuple(obj: &Bound<'_, PyAny>) -> PyResult<Payload> {
    let py = obj.py();
    let bad = || {
        Domain::Model.setting(
            py,
            "payload",
            None,
            "payload must be (mass kg, (cx, cy, cz) m, inertia kg·m²)",
        )
    };
    let n = obj.len().map_err(|_| bad())?;
    if !(n == 2 || n == 3) {
        return Err(bad());
    }
    let mass: f64 = obj.get_item(0)?.extract().map_err(|_| bad())?;
    let com = convert::fixed::<3>(&obj.get_item(1)?, "payload com", Domain::Model)?;
    let inertia = if n == 3 {
        inertia_from(Some(&obj.get_item(2)?))?
    } else {
        [0.0; 6]
    };
    Ok(Payload::from_components(mass, com, inertia))
}

/// The simulated arm (SI units: rad, m, s, N·m). It owns a copy of the arm model; the payload it
/// carries is its own, unknown to any controller.
///
/// `Plant(arm, *, dt=1e-3, seed=0, velocity_noise=0.2, noise_floor=1e-3, encoder_counts=4000,
/// sensor_side="motor", delay_ticks=0, payload=None, backlash=None, stiction=True,
/// friction=True, drives=True, brakes=True, brakes_engaged=True, brake_release_threshold=0.5,
/// tank=None, q0=None, qd0=None, substeps=1, backlash_substeps=5, end_stops=True,
/// end_stop_frequency=50.0, end_stop_damping_ratio=1.0)`
///
/// * `payload`: `(mass_kg, (cx, cy, cz), inertia)` in the flange frame, the inertia as
///   `(Ixx, Iyy, Izz, Ixy, Iyz, Ixz)` or a 3×3 matrix (kg·m²);
/// * `backlash`: `None` or `True` uses the model's gear play, `False` none, a float (rad) sets
///   every joint's total play;
/// * `encoder_counts`: counts per revolution of the sensed shaft, `None` for exact positions;
/// * `tank`: `((xmin, ymin, zmin), (xmax, ymax, zmax), linear_drag)` or with a fourth
///   `quadratic_drag`; N·s/m, N·s²/m², base frame, m;
/// * `brake_release_threshold`: a command above it (N·m) releases that joint's brake; `None`:
///   only `release_brakes()` does;
/// * `dt` (s): the control period; `velocity_noise` (fraction of the speed) and `noise_floor`
///   (rad/s): the tachometer's noise; `delay_ticks`: periods the sensors lag; `q0` (rad), `qd0`
///   (rad/s): the start state (`q0` within each joint's range: `SimError` naming the joint
///   otherwise); `substeps`: integration steps per period;
/// * `end_stops`: a stiff, damped contact at each joint's range (`False`: a joint may run past
///   it); `end_stop_frequency` (Hz) its natural frequency against the joint's own inertia and
///   `end_stop_damping_ratio` its damping; a stop the sub-step cannot integrate (above 71 Hz at
///   one sub-step of 1 ms, or the default 50 Hz with periods above 1.43 ms at one sub-step) is
///   refused, naming `end_stop_frequency`: raise `substeps`, lower the frequency, or turn the
///   stops off.
///
/// `friction` switches Coulomb and viscous friction together and `drives` the current limit and
/// back-EMF together (the core's `PlantConfig::with_friction` / `with_drive_limits`). Raises
/// `SimError` for a bad option (`.setting` names it) and `ModelError` for a bad payload.
#[pyclass(module = "armctl", name = "Plant")]
pub struct Plant {
    pub(crate) inner: CorePlant,
}

#[pymethods]
impl Plant {
    #[new]
    #[pyo3(signature = (arm, *, dt=1e-3, seed=0, velocity_noise=0.2, noise_floor=1e-3, encoder_counts=Some(4000),
        sensor_side="motor", delay_ticks=0, payload=None, backlash=None, stiction=true, friction=true, drives=true,
        brakes=true, brakes_engaged=true, brake_release_threshold=Some(0.5), tank=None, q0=None, qd0=None,
        substeps=1, backlash_substeps=5, end_stops=true, end_stop_frequency=50.0, end_stop_damping_ratio=1.0),
        // the defaults as Python shows them (pyo3 prints a Some(...) default as Ellipsis)
        text_signature = "(arm, *, dt=0.001, seed=0, velocity_noise=0.2, noise_floor=0.001, encoder_counts=4000, sensor_side='motor', delay_ticks=0, payload=None, backlash=None, stiction=True, friction=True, drives=True, brakes=True, brakes_engaged=True, brake_release_threshold=0.5, tank=None, q0=None, qd0=None, substeps=1, backlash_substeps=5, end_stops=True, end_stop_frequency=50.0, end_stop_damping_ratio=1.0)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        arm: PyRef<'_, Arm>,
        dt: f64,
        seed: u64,
        velocity_noise: f64,
        noise_floor: f64,
        encoder_counts: Option<u32>,
        sensor_side: &str,
        delay_ticks: usize,
        payload: Option<Bound<'_, PyAny>>,
        backlash: Option<Bound<'_, PyAny>>,
        stiction: bool,
        friction: bool,
        drives: bool,
        brakes: bool,
        brakes_engaged: bool,
        brake_release_threshold: Option<f64>,
        tank: Option<Bound<'_, PyAny>>,
        q0: Option<Bound<'_, PyAny>>,
        qd0: Option<Bound<'_, PyAny>>,
        substeps: u32,
        backlash_substeps: u32,
        end_stops: bool,
        end_stop_frequency: f64,
        end_stop_damping_ratio: f64,
    ) -> PyResult<Self> {
        let mut model = arm.model.clone();
        let mut cfg = PlantConfig {
            dt,
            substeps,
            backlash_substeps,
            end_stops,
            end_stop_frequency,
            end_stop_damping_ratio,
            ..PlantConfig::default()
        };
        cfg.sensors.velocity_noise = velocity_noise;
        cfg.sensors.velocity_noise_floor = noise_floor;
        cfg.sensors.encoder_counts = encoder_counts;
        cfg.sensors.delay_ticks = delay_ticks;
        cfg.sensors.side = match sensor_side {
            "motor" => SensorSide::Motor,
            "link" => SensorSide::Link,
            other => {
                return Err(Domain::Sim.setting(
                    py,
                    "sensor_side",
                    None,
                    format!("sensor_side must be \"motor\" or \"link\", not {other:?}"),
                ))
            }
        };
        if let Some(b) = backlash.filter(|b| !b.is_none()) {
            if let Ok(on) = b.extract::<bool>() {
                cfg.backlash = on;
            } else {
                let gap: f64 = b.extract().map_err(|_| {
                    Domain::Sim.setting(
                        py,
                        "backlash",
                        None,
                        "backlash must be True, False or a total play in rad",
                    )
                })?;
                guard(|| model.set_backlash(gap).map_err(|e| errors::model(py, e)))?;
            }
        }
        // the flags are merged by the core (friction: Coulomb and viscous; drives: current
        // limit and back-EMF); the binding only parses them
        cfg = cfg.with_friction(friction).with_drive_limits(drives);
        cfg.stiction = stiction;
        cfg.brakes = brakes;
        cfg.brakes_engaged_at_start = brakes_engaged;
        cfg.brake_release_threshold = brake_release_threshold;
        if let Some(t) = tank.filter(|t| !t.is_none()) {
            cfg.medium = Some(tank_from(&t)?);
        }
        if let Some(p) = payload.filter(|p| !p.is_none()) {
            let load = payload_tuple(&p)?;
            guard(|| model.set_payload(load).map_err(|e| errors::model(py, e)))?;
        }
        let mut inner = guard(|| CorePlant::new(model, cfg, seed).map_err(|e| err(py, e)))?;
        if q0.is_some() || qd0.is_some() {
            let n = inner.dof();
            let mut q = [0.0; MAX_DOF];
            q[..n].copy_from_slice(&inner.state().position[..n]);
            let q = match convert::optional_vector(q0.as_ref(), "q0", Expect::Arm(n), Domain::Sim)?
            {
                Some(v) => *v.as_array(),
                None => q,
            };
            // a start outside a joint's range: the end stop would throw the joint back at the
            // first step (the core's reset allows it, for the end stops' own tests)
            for (i, j) in inner.model().joints().iter().enumerate() {
                if !(q[i] >= j.min_position && q[i] <= j.max_position) {
                    return Err(Domain::Sim.setting(
                        py,
                        "q0",
                        Some(i),
                        format!(
                            "joint {i}: q0 = {} lies outside the joint's range [{}, {}]",
                            q[i], j.min_position, j.max_position
                        ),
                    ));
                }
            }
            let qd =
                match convert::optional_vector(qd0.as_ref(), "qd0", Expect::Arm(n), Domain::Sim)? {
                    Some(v) => *v.as_array(),
                    None => [0.0; MAX_DOF],
                };
            guard(|| inner.reset(&q[..n], &qd[..n]).map_err(|e| err(py, e)))?;
        }
        Ok(Self { inner })
    }

    /// Advance one control period (`dt` s) under the torque command `torque` (N·m, N for a
    /// prismatic joint; one per joint). Raises `SimError` naming the joint for a wrong length or
    /// a non-finite command, or when the step diverges (the state is kept).
    fn step(&mut self, py: Python<'_>, torque: &Bound<'_, PyAny>) -> PyResult<()> {
        let tau = convert::vector(torque, "torque", Expect::Arm(self.inner.dof()), Domain::Sim)?;
        guard(|| self.inner.step(&tau).map_err(|e| err(py, e)))
    }

    /// What the sensors read: `(position, velocity)` as float arrays (rad, rad/s). The time
    /// the reading was taken is `measure_with_time()`'s; `with_time=True` (which made this
    /// return three values) is deprecated and warns.
    #[pyo3(signature = (with_time=false))]
    fn measure<'py>(
        &self,
        py: Python<'py>,
        with_time: bool,
    ) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        if with_time {
            PyErr::warn(
                py,
                &py.get_type::<pyo3::exceptions::PyDeprecationWarning>(),
                c"armctl: Plant.measure(with_time=True) is deprecated and goes in the next release: use Plant.measure_with_time()",
                1,
            )?;
            return self.measure_with_time(py);
        }
        let m = self.inner.measure();
        pyo3::types::PyTuple::new(
            py,
            [
                PyArray1::from_slice(py, &m.position).into_any(),
                PyArray1::from_slice(py, &m.velocity).into_any(),
            ],
        )
    }

    /// What the sensors read and when: `(time, position, velocity)`, `time` (s) the instant
    /// the reading was taken (earlier than `t` by `delay_ticks` periods), the arrays in rad and
    /// rad/s.
    fn measure_with_time<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        let m = self.inner.measure();
        pyo3::types::PyTuple::new(
            py,
            [
                m.time.into_pyobject(py)?.into_any(),
                PyArray1::from_slice(py, &m.position).into_any(),
                PyArray1::from_slice(py, &m.velocity).into_any(),
            ],
        )
    }

    /// The true state, an `armctl.PlantState` (`to_dict()` the earlier dict) of float arrays
    /// (one entry per joint): `position`, `velocity` (link side), `motor_position`,
    /// `motor_velocity` (rotor, in joint units) (rad, rad/s; `q`, `qd`, `motor_q`, `motor_qd`
    /// are their deprecated names and the keys of `to_dict()`), `drive_torque` (N·m),
    /// `current` (A), `gear_torque`, `stop_torque` (N·m; the end stop's, zero within the range);
    /// bool arrays `brake_engaged`, `stuck`; and `t` (s).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = self.inner.state();
        let n = s.dof;
        let d = PyDict::new(py);
        d.set_item("t", s.time)?;
        d.set_item("q", PyArray1::from_slice(py, &s.position[..n]))?;
        d.set_item("qd", PyArray1::from_slice(py, &s.velocity[..n]))?;
        d.set_item("motor_q", PyArray1::from_slice(py, &s.motor_position[..n]))?;
        d.set_item("motor_qd", PyArray1::from_slice(py, &s.motor_velocity[..n]))?;
        d.set_item(
            "drive_torque",
            PyArray1::from_slice(py, &s.drive_torque[..n]),
        )?;
        d.set_item("current", PyArray1::from_slice(py, &s.current[..n]))?;
        d.set_item("gear_torque", PyArray1::from_slice(py, &s.gear_torque[..n]))?;
        d.set_item("stop_torque", PyArray1::from_slice(py, &s.stop_torque[..n]))?;
        d.set_item(
            "brake_engaged",
            PyArray1::from_slice(py, &s.brake_engaged[..n]),
        )?;
        d.set_item("stuck", PyArray1::from_slice(py, &s.stuck[..n]))?;
        crate::results::record(py, "PlantState", d)
    }

    /// Simulated time, s.
    #[getter]
    fn t(&self) -> f64 {
        self.inner.state().time
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// Put the arm at `q` (rad) with velocities `qd` (rad/s, default zero); time restarts at 0.
    /// Raises `SimError` naming the joint.
    #[pyo3(signature = (q, qd=None))]
    fn reset(
        &mut self,
        py: Python<'_>,
        q: &Bound<'_, PyAny>,
        qd: Option<Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let n = self.inner.dof();
        let q = convert::vector(q, "q", Expect::Arm(n), Domain::Sim)?;
        let qd = convert::optional_vector(qd.as_ref(), "qd", Expect::Arm(n), Domain::Sim)?
            .map(|v| *v.as_array())
            .unwrap_or([0.0; MAX_DOF]);
        guard(|| self.inner.reset(&q, &qd[..n]).map_err(|e| err(py, e)))
    }

    /// Attach a load at the flange: `mass` (kg), centre of mass `com` (3-vector, m) and
    /// `inertia` about it, six components `(Ixx, Iyy, Izz, Ixy, Iyz, Ixz)` or a symmetric 3×3
    /// matrix (kg·m²), flange frame. Raises `ModelError`.
    #[pyo3(signature = (mass, com=None, inertia=None))]
    fn set_payload(
        &mut self,
        py: Python<'_>,
        mass: f64,
        com: Option<Bound<'_, PyAny>>,
        inertia: Option<Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let com = match com.filter(|c| !c.is_none()) {
            Some(c) => convert::fixed::<3>(&c, "com", Domain::Model)?,
            None => [0.0; 3],
        };
        let i = inertia_from(inertia.as_ref())?;
        guard(|| {
            self.inner
                .set_payload(Payload::from_components(mass, com, i))
                .map_err(|e| err(py, e))
        })
    }

    /// Let go of the load.
    fn drop_payload(&mut self) {
        self.inner.drop_payload();
    }

    /// Release every brake.
    fn release_brakes(&mut self) {
        self.inner.set_brakes(false);
    }

    /// Engage every brake.
    fn engage_brakes(&mut self) {
        self.inner.set_brakes(true);
    }

    /// Put the arm in a tank, `((xmin, ymin, zmin), (xmax, ymax, zmax), linear_drag)` or with a
    /// fourth `quadratic_drag` (base frame, m; N·s/m, N·s²/m²), or take it out (`None`). Raises
    /// `SimError`.
    #[pyo3(signature = (tank=None))]
    fn set_tank(&mut self, py: Python<'_>, tank: Option<Bound<'_, PyAny>>) -> PyResult<()> {
        let medium = match tank.filter(|t| !t.is_none()) {
            Some(t) => Some(tank_from(&t)?),
            None => None,
        };
        guard(|| self.inner.set_medium(medium).map_err(|e| err(py, e)))
    }

    /// The arm the plant simulates, as plain data (for exporting it, e.g. to MJCF): an
    /// `armctl.PlantDescription` (`to_dict()` the earlier nested dict) with `joints` (a list of
    /// `armctl.JointDescription`: `name`, `kind`, `pos` (m) and `quat` (w, x, y, z) of the
    /// placement from the parent frame, `axis`, `mass` (kg), `com` (m), `inertia` (3×3, kg·m²,
    /// about the COM in the joint's moving frame), `range` (rad), joint-side `armature` (kg·m²),
    /// `viscous` (N·m·s/rad), `coulomb` (+, −) and `stiction` (+, −) (N·m), `max_torque` (N·m),
    /// `no_load_speed` (rad/s), `brake_torque` (N·m), `backlash` (rad)), `flange_pos`,
    /// `flange_quat`, `gravity` (m/s²) and `payload` (an `armctl.PayloadDescription`: `mass`
    /// kg, `com` m, `inertia` kg·m²).
    fn describe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let m = self.inner.model();
        let joints = pyo3::types::PyList::empty(py);
        let vec = |v: &[f64]| PyArray1::from_slice(py, v);
        let mat = |i: &armctl::nalgebra::Matrix3<f64>| -> PyResult<Bound<'py, PyArray2<f64>>> {
            convert::array2(py, (0..9).map(|k| i[(k / 3, k % 3)]).collect(), 3, 3)
        };
        for j in m.joints() {
            let d = PyDict::new(py);
            let t = j.placement.translation.vector;
            let q = j.placement.rotation;
            d.set_item("name", &j.name)?;
            d.set_item("kind", format!("{:?}", j.kind).to_lowercase())?;
            d.set_item("pos", vec(&[t.x, t.y, t.z]))?;
            d.set_item("quat", vec(&[q.w, q.i, q.j, q.k]))?;
            d.set_item("axis", vec(&[j.axis.x, j.axis.y, j.axis.z]))?;
            d.set_item("mass", j.link.mass)?;
            d.set_item("com", vec(&[j.link.com.x, j.link.com.y, j.link.com.z]))?;
            d.set_item("inertia", mat(&j.link.inertia)?)?;
            d.set_item("range", vec(&[j.min_position, j.max_position]))?;
            let dr = &j.drive;
            d.set_item("armature", dr.armature())?;
            d.set_item("viscous", dr.viscous_link())?;
            d.set_item(
                "coulomb",
                vec(&[dr.coulomb_link(true), dr.coulomb_link(false)]),
            )?;
            d.set_item(
                "stiction",
                vec(&[dr.stiction_link(true), dr.stiction_link(false)]),
            )?;
            d.set_item("max_torque", dr.max_torque())?;
            d.set_item("no_load_speed", dr.no_load_speed)?;
            d.set_item("brake_torque", dr.brake_torque)?;
            d.set_item("backlash", dr.backlash)?;
            joints.append(d)?;
        }
        let out = PyDict::new(py);
        out.set_item("joints", joints)?;
        let t = m.flange().translation.vector;
        let q = m.flange().rotation;
        out.set_item("flange_pos", vec(&[t.x, t.y, t.z]))?;
        out.set_item("flange_quat", vec(&[q.w, q.i, q.j, q.k]))?;
        out.set_item(
            "gravity",
            vec(&[m.gravity().x, m.gravity().y, m.gravity().z]),
        )?;
        let p = PyDict::new(py);
        let load = m.payload();
        p.set_item("mass", load.mass)?;
        p.set_item("com", vec(&[load.com.x, load.com.y, load.com.z]))?;
        p.set_item("inertia", mat(&load.inertia)?)?;
        out.set_item("payload", p)?;
        crate::results::record(py, "PlantDescription", out)
    }

    /// Everything that changes as the plant runs (true state, brakes, stuck flags, sensor delay
    /// history, noise generator, payload, tank), to put back with `restore`.
    fn snapshot(&self) -> PlantSnapshot {
        PlantSnapshot {
            inner: self.inner.snapshot(),
        }
    }

    /// Put the plant back exactly as it was at `snapshot`: the run that follows repeats, bit
    /// for bit, the run that followed then. Raises `SimError` for a snapshot of another arm or
    /// configuration (nothing is changed then).
    fn restore(&mut self, py: Python<'_>, snapshot: PyRef<'_, PlantSnapshot>) -> PyResult<()> {
        guard(|| self.inner.restore(&snapshot.inner).map_err(|e| err(py, e)))
    }

    /// Kinetic plus gravitational energy of links, rotors and payload, J.
    fn mechanical_energy(&self, py: Python<'_>) -> PyResult<f64> {
        guard(|| self.inner.mechanical_energy().map_err(|e| err(py, e)))
    }

    /// `Plant(arm='vicarm', dof=6, dt=0.001, t=0.25)`: the simulated arm's name, its joint
    /// count, the control period (s) and the simulated time (s).
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "Plant(arm={}, dof={}, dt={}, t={})",
            convert::py_repr(py, self.inner.model().name.as_str()),
            self.inner.dof(),
            convert::py_repr(py, self.inner.config().dt),
            convert::py_repr(py, self.inner.state().time)
        )
    }
}

/// A plant's whole changing state at one instant, from `Plant.snapshot()`; give it to
/// `Plant.restore()`. Opaque but for `t`, the simulated time it was taken at (s).
#[pyclass(module = "armctl", name = "PlantSnapshot", frozen)]
pub struct PlantSnapshot {
    inner: CoreSnapshot,
}

#[pymethods]
impl PlantSnapshot {
    /// Simulated time when the snapshot was taken, s.
    #[getter]
    fn t(&self) -> f64 {
        self.inner.state().time
    }

    /// `PlantSnapshot(t=0.25)`: the simulated time it was taken at (s).
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "PlantSnapshot(t={})",
            convert::py_repr(py, self.inner.state().time)
        )
    }
}

fn tank_from(t: &Bound<'_, PyAny>) -> PyResult<WaterTank> {
    let py = t.py();
    let bad = || {
        Domain::Sim.setting(
            py,
            "tank",
            None,
            "tank must be ((xmin, ymin, zmin), (xmax, ymax, zmax), linear_drag) or with a fourth quadratic_drag (m, N·s/m, N·s²/m²)",
        )
    };
    let n = t.len().map_err(|_| bad())?;
    if !(n == 3 || n == 4) {
        return Err(bad());
    }
    let min = convert::fixed::<3>(&t.get_item(0)?, "tank min", Domain::Sim)?;
    let max = convert::fixed::<3>(&t.get_item(1)?, "tank max", Domain::Sim)?;
    let linear_drag: f64 = t.get_item(2)?.extract().map_err(|_| bad())?;
    let quadratic_drag: f64 = if n == 4 {
        t.get_item(3)?.extract().map_err(|_| bad())?
    } else {
        0.0
    };
    Ok(WaterTank {
        min,
        max,
        linear_drag,
        quadratic_drag,
    })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Plant>()?;
    m.add_class::<PlantSnapshot>()?;
    Ok(())
}
