//! Python bindings of `armctl::sim`: the `Plant` class.

use crate::arm::Arm;
use armctl::arm::Payload;
use armctl::sim::{Plant as CorePlant, PlantConfig, PlantSnapshot as CoreSnapshot, SensorSide, SimError, WaterTank};
use armctl::MAX_DOF;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn err(e: SimError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Read a vector of floats from a numpy array or any sequence, into a fixed buffer; returns its
/// length.
fn read_vec(obj: &Bound<'_, PyAny>, buf: &mut [f64; MAX_DOF]) -> PyResult<usize> {
    if let Ok(a) = obj.extract::<PyReadonlyArray1<'_, f64>>() {
        let s = a.as_slice()?;
        if s.len() > MAX_DOF {
            return Err(PyValueError::new_err(format!("{} entries: more than any arm's {MAX_DOF} joints", s.len())));
        }
        buf[..s.len()].copy_from_slice(s);
        return Ok(s.len());
    }
    let v: Vec<f64> = obj.extract()?;
    if v.len() > MAX_DOF {
        return Err(PyValueError::new_err(format!("{} entries: more than any arm's {MAX_DOF} joints", v.len())));
    }
    buf[..v.len()].copy_from_slice(&v);
    Ok(v.len())
}

/// Inertia about the centre of mass (kg·m²) given as six components `(Ixx, Iyy, Izz, Ixy,
/// Iyz, Ixz)` or as a symmetric 3×3 matrix.
fn inertia_from(obj: Option<&Bound<'_, PyAny>>) -> PyResult<[f64; 6]> {
    let Some(obj) = obj else { return Ok([0.0; 6]) };
    if let Ok(six) = obj.extract::<[f64; 6]>() {
        return Ok(six);
    }
    let m: [[f64; 3]; 3] = obj
        .extract()
        .map_err(|_| PyValueError::new_err("inertia must be six components (Ixx, Iyy, Izz, Ixy, Iyz, Ixz) or a 3×3 matrix"))?;
    for (r, c) in [(0, 1), (1, 2), (0, 2)] {
        if m[r][c] != m[c][r] {
            return Err(PyValueError::new_err(format!("inertia matrix is not symmetric: [{r}][{c}] = {} but [{c}][{r}] = {}", m[r][c], m[c][r])));
        }
    }
    Ok([m[0][0], m[1][1], m[2][2], m[0][1], m[1][2], m[0][2]])
}

fn payload_from(mass: f64, com: [f64; 3], inertia: [f64; 6]) -> Payload {
    Payload::from_components(mass, com, inertia)
}

/// The simulated arm (SI units: rad, m, s, N·m). It owns a copy of the arm model; the payload it
/// carries is its own, unknown to any controller.
///
/// `Plant(arm, *, dt=1e-3, seed=0, velocity_noise=0.2, noise_floor=1e-3, encoder_counts=4000,
/// sensor_side="motor", delay_ticks=0, payload=None, backlash=True, stiction=True,
/// friction=True, drives=True, brakes=True, brakes_engaged=True, brake_release_threshold=0.5,
/// tank=None, q0=None, qd0=None, substeps=1, backlash_substeps=5)`
///
/// * `payload`: `(mass_kg, (cx, cy, cz), inertia)` in the flange frame, the inertia as
///   `(Ixx, Iyy, Izz, Ixy, Iyz, Ixz)` or a 3×3 matrix (kg·m²);
/// * `backlash`: `True` uses the model's gear play, `False` none, a float (rad) sets every
///   joint's total play;
/// * `encoder_counts`: counts per revolution of the sensed shaft, `None` for exact positions;
/// * `tank`: `((xmin, ymin, zmin), (xmax, ymax, zmax), linear_drag)` or with a fourth
///   `quadratic_drag`; N·s/m, N·s²/m², base frame, m;
/// * `brake_release_threshold`: a command above it (N·m) releases that joint's brake; `None`:
///   only `release_brakes()` does.
#[pyclass(module = "armctl", name = "Plant")]
pub struct Plant {
    inner: CorePlant,
}

#[pymethods]
impl Plant {
    #[new]
    #[pyo3(signature = (arm, *, dt=1e-3, seed=0, velocity_noise=0.2, noise_floor=1e-3, encoder_counts=Some(4000),
        sensor_side="motor", delay_ticks=0, payload=None, backlash=None, stiction=true, friction=true, drives=true,
        brakes=true, brakes_engaged=true, brake_release_threshold=Some(0.5), tank=None, q0=None, qd0=None,
        substeps=1, backlash_substeps=5))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        arm: PyRef<'_, Arm>,
        dt: f64,
        seed: u64,
        velocity_noise: f64,
        noise_floor: f64,
        encoder_counts: Option<u32>,
        sensor_side: &str,
        delay_ticks: usize,
        payload: Option<(f64, [f64; 3], Bound<'_, PyAny>)>,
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
    ) -> PyResult<Self> {
        let mut model = arm.model.clone();
        let mut cfg = PlantConfig { dt, substeps, backlash_substeps, ..PlantConfig::default() };
        cfg.sensors.velocity_noise = velocity_noise;
        cfg.sensors.velocity_noise_floor = noise_floor;
        cfg.sensors.encoder_counts = encoder_counts;
        cfg.sensors.delay_ticks = delay_ticks;
        cfg.sensors.side = match sensor_side {
            "motor" => SensorSide::Motor,
            "link" => SensorSide::Link,
            other => return Err(PyValueError::new_err(format!("sensor_side must be 'motor' or 'link', not {other:?}"))),
        };
        if let Some(b) = backlash {
            if let Ok(on) = b.extract::<bool>() {
                cfg.backlash = on;
            } else {
                let gap: f64 = b.extract()?;
                model.set_backlash(gap).map_err(|e| err(e.into()))?;
            }
        }
        cfg = cfg.with_friction(friction).with_drive_limits(drives);
        cfg.stiction = stiction;
        cfg.brakes = brakes;
        cfg.brakes_engaged_at_start = brakes_engaged;
        cfg.brake_release_threshold = brake_release_threshold;
        if let Some(t) = tank {
            cfg.medium = Some(tank_from(&t)?);
        }
        if let Some((m, c, i)) = payload {
            model.set_payload(payload_from(m, c, inertia_from(Some(&i))?)).map_err(|e| err(e.into()))?;
        }
        let mut inner = CorePlant::new(model, cfg, seed).map_err(err)?;
        if q0.is_some() || qd0.is_some() {
            let n = inner.dof();
            let (mut q, mut qd) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
            q[..n].copy_from_slice(&inner.state().q[..n]);
            let nq = match &q0 {
                Some(o) => read_vec(o, &mut q)?,
                None => n,
            };
            let nqd = match &qd0 {
                Some(o) => read_vec(o, &mut qd)?,
                None => n,
            };
            inner.reset(&q[..nq], &qd[..nqd]).map_err(err)?;
        }
        Ok(Self { inner })
    }

    /// Advance one control period under the torque command (N·m, one per joint).
    fn step(&mut self, torque: &Bound<'_, PyAny>) -> PyResult<()> {
        let mut buf = [0.0; MAX_DOF];
        let n = read_vec(torque, &mut buf)?;
        self.inner.step(&buf[..n]).map_err(err)
    }

    /// What the sensors read: `(q, qd)` as numpy arrays (rad, rad/s).
    fn measure<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let m = self.inner.measure();
        (PyArray1::from_slice(py, &m.position), PyArray1::from_slice(py, &m.velocity))
    }

    /// The true state as a dict: `q`, `qd`, `motor_q`, `motor_qd` (rad, rad/s), `t` (s),
    /// `drive_torque` (N·m), `current` (A), `gear_torque` (N·m), `brake_engaged`, `stuck`.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.inner.state();
        let n = s.dof;
        let d = PyDict::new(py);
        d.set_item("t", s.time)?;
        d.set_item("q", PyArray1::from_slice(py, &s.q[..n]))?;
        d.set_item("qd", PyArray1::from_slice(py, &s.qd[..n]))?;
        d.set_item("motor_q", PyArray1::from_slice(py, &s.motor_q[..n]))?;
        d.set_item("motor_qd", PyArray1::from_slice(py, &s.motor_qd[..n]))?;
        d.set_item("drive_torque", PyArray1::from_slice(py, &s.drive_torque[..n]))?;
        d.set_item("current", PyArray1::from_slice(py, &s.current[..n]))?;
        d.set_item("gear_torque", PyArray1::from_slice(py, &s.gear_torque[..n]))?;
        d.set_item("brake_engaged", s.brake_engaged[..n].to_vec())?;
        d.set_item("stuck", s.stuck[..n].to_vec())?;
        Ok(d)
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
    #[pyo3(signature = (q, qd=None))]
    fn reset(&mut self, q: &Bound<'_, PyAny>, qd: Option<Bound<'_, PyAny>>) -> PyResult<()> {
        let (mut qb, mut qdb) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
        let nq = read_vec(q, &mut qb)?;
        let nqd = match &qd {
            Some(o) => read_vec(o, &mut qdb)?,
            None => nq,
        };
        self.inner.reset(&qb[..nq], &qdb[..nqd]).map_err(err)
    }

    /// Attach a load at the flange: mass (kg), centre of mass (m) and inertia about it, six
    /// components `(Ixx, Iyy, Izz, Ixy, Iyz, Ixz)` or a 3×3 matrix (kg·m²), flange frame.
    #[pyo3(signature = (mass, com=[0.0; 3], inertia=None))]
    fn set_payload(&mut self, mass: f64, com: [f64; 3], inertia: Option<Bound<'_, PyAny>>) -> PyResult<()> {
        let i = inertia_from(inertia.as_ref())?;
        self.inner.set_payload(payload_from(mass, com, i)).map_err(err)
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

    /// Put the arm in a tank (same form as the constructor's `tank`), or take it out (`None`).
    #[pyo3(signature = (tank=None))]
    fn set_tank(&mut self, tank: Option<Bound<'_, PyAny>>) -> PyResult<()> {
        let medium = match tank {
            Some(t) => Some(tank_from(&t)?),
            None => None,
        };
        self.inner.set_medium(medium).map_err(err)
    }

    /// The arm the plant simulates, as plain data (for exporting it, e.g. to MJCF): a dict with
    /// `joints` (a list of dicts: `name`, `kind`, `pos` (m) and `quat` (w, x, y, z) of the
    /// placement from the parent frame, `axis`, `mass` (kg), `com` (m), `inertia` (3×3, kg·m²,
    /// about the COM in the joint's moving frame), `range` (rad), joint-side `armature` (kg·m²),
    /// `viscous` (N·m·s/rad), `coulomb` (+, −) and `stiction` (+, −) (N·m), `max_torque` (N·m),
    /// `no_load_speed` (rad/s), `brake_torque` (N·m), `backlash` (rad)), `flange_pos`,
    /// `flange_quat`, `gravity` (m/s²) and `payload` (`mass`, `com`, `inertia`).
    fn describe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = self.inner.model();
        let joints = pyo3::types::PyList::empty(py);
        let mat = |i: &armctl::nalgebra::Matrix3<f64>| -> Vec<Vec<f64>> { (0..3).map(|r| (0..3).map(|c| i[(r, c)]).collect()).collect() };
        for j in m.joints() {
            let d = PyDict::new(py);
            let t = j.placement.translation.vector;
            let q = j.placement.rotation;
            d.set_item("name", &j.name)?;
            d.set_item("kind", format!("{:?}", j.kind).to_lowercase())?;
            d.set_item("pos", [t.x, t.y, t.z])?;
            d.set_item("quat", [q.w, q.i, q.j, q.k])?;
            d.set_item("axis", [j.axis.x, j.axis.y, j.axis.z])?;
            d.set_item("mass", j.link.mass)?;
            d.set_item("com", [j.link.com.x, j.link.com.y, j.link.com.z])?;
            d.set_item("inertia", mat(&j.link.inertia))?;
            d.set_item("range", (j.min_position, j.max_position))?;
            let dr = &j.drive;
            d.set_item("armature", dr.armature())?;
            d.set_item("viscous", dr.viscous_link())?;
            d.set_item("coulomb", (dr.coulomb_link(true), dr.coulomb_link(false)))?;
            d.set_item("stiction", (dr.stiction_link(true), dr.stiction_link(false)))?;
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
        out.set_item("flange_pos", [t.x, t.y, t.z])?;
        out.set_item("flange_quat", [q.w, q.i, q.j, q.k])?;
        out.set_item("gravity", [m.gravity().x, m.gravity().y, m.gravity().z])?;
        let p = PyDict::new(py);
        let load = m.payload();
        p.set_item("mass", load.mass)?;
        p.set_item("com", [load.com.x, load.com.y, load.com.z])?;
        p.set_item("inertia", mat(&load.inertia))?;
        out.set_item("payload", p)?;
        Ok(out)
    }

    /// Everything that changes as the plant runs (true state, brakes, stuck flags, sensor delay
    /// history, noise generator, payload, tank), to put back with `restore`.
    fn snapshot(&self) -> PlantSnapshot {
        PlantSnapshot { inner: self.inner.snapshot() }
    }

    /// Put the plant back exactly as it was at `snapshot`: the run that follows repeats, bit
    /// for bit, the run that followed then. Raises ValueError for a snapshot of another arm or
    /// configuration (nothing is changed then).
    fn restore(&mut self, snapshot: PyRef<'_, PlantSnapshot>) -> PyResult<()> {
        self.inner.restore(&snapshot.inner).map_err(err)
    }

    /// Kinetic plus gravitational energy of links, rotors and payload, J.
    fn mechanical_energy(&self) -> PyResult<f64> {
        self.inner.mechanical_energy().map_err(err)
    }
}

/// A plant's whole changing state at one instant, from `Plant.snapshot()`; give it to
/// `Plant.restore()`. Opaque.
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
}

fn tank_from(t: &Bound<'_, PyAny>) -> PyResult<WaterTank> {
    if let Ok((min, max, lin)) = t.extract::<([f64; 3], [f64; 3], f64)>() {
        return Ok(WaterTank { min, max, linear_drag: lin, quadratic_drag: 0.0 });
    }
    let (min, max, lin, quad): ([f64; 3], [f64; 3], f64, f64) = t.extract()?;
    Ok(WaterTank { min, max, linear_drag: lin, quadratic_drag: quad })
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Plant>()?;
    m.add_class::<PlantSnapshot>()?;
    Ok(())
}
