//! The algorithms checked against each other and against quantities computed another way
//! (energies and potentials from the forward kinematics, by finite differences).

use super::*;
use crate::arm::kinematics::link_poses;
use crate::arm::{DhConvention, DhLink, Drive, Inertia, Joint, JointKind};
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, UnitVector3, Vector3};

/// A small deterministic generator (SplitMix64), so every failure reproduces.
pub(super) struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    pub fn vec(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(lo, hi)).collect()
    }
    fn unit(&mut self) -> Vector3<f64> {
        loop {
            let v = Vector3::new(
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
            );
            let n = v.norm();
            if n > 0.2 && n < 1.0 {
                return v / n;
            }
        }
    }
    fn inertia(&mut self) -> Inertia {
        // A physical inertia: principal moments obeying the triangle inequality, rotated.
        let m = self.uniform(0.2, 5.0);
        let (a, b) = (self.uniform(0.01, 0.2), self.uniform(0.01, 0.2));
        let c = self.uniform((a - b).abs() + 0.005, a + b);
        let r = UnitQuaternion::from_axis_angle(
            &UnitVector3::new_normalize(self.unit()),
            self.uniform(-3.0, 3.0),
        );
        let rm = r.to_rotation_matrix().into_inner();
        Inertia {
            mass: m,
            com: Vector3::new(
                self.uniform(-0.2, 0.2),
                self.uniform(-0.2, 0.2),
                self.uniform(-0.2, 0.2),
            ),
            inertia: rm * Matrix3::from_diagonal(&Vector3::new(a, b, c)) * rm.transpose(),
        }
    }
}

/// An arm with arbitrary placements, tilted axes, revolute and prismatic joints, and full
/// inertias with off-diagonal terms: exercises every path the built-in models do not.
pub(super) fn random_arm(rng: &mut Rng, n: usize) -> ArmModel {
    let mut joints = Vec::new();
    for i in 0..n {
        let kind = if i % 3 == 2 {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        };
        let axis = if i % 2 == 0 {
            Vector3::z_axis()
        } else {
            UnitVector3::new_normalize(rng.unit())
        };
        let placement = Isometry3::from_parts(
            Translation3::new(
                rng.uniform(-0.4, 0.4),
                rng.uniform(-0.4, 0.4),
                rng.uniform(-0.4, 0.4),
            ),
            UnitQuaternion::from_axis_angle(
                &UnitVector3::new_normalize(rng.unit()),
                rng.uniform(-3.0, 3.0),
            ),
        );
        joints.push(Joint {
            name: format!("j{i}"),
            kind,
            placement,
            axis,
            link: rng.inertia(),
            min_position: -10.0,
            max_position: 10.0,
            drive: Drive {
                rotor_inertia: rng.uniform(0.0, 1e-3),
                gear_ratio: 30.0,
                ..Drive::ideal()
            },
        });
    }
    let flange = Isometry3::from_parts(
        Translation3::new(0.0, 0.05, 0.1),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.7),
    );
    let gravity = Vector3::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), -9.81);
    let mut model = ArmModel::new("random", joints, flange, gravity).expect("random arm is valid");
    model
        .set_payload(rng.inertia())
        .expect("random payload is valid");
    model
}

/// A Stanford-like RRPRRR arm from a standard DH table (prismatic third joint).
pub(super) fn rrprrr() -> ArmModel {
    let r = |d: f64, a: f64, alpha: f64, kind| DhLink {
        a,
        alpha,
        d,
        theta: 0.0,
        kind,
    };
    let table = [
        r(
            0.412,
            0.0,
            -std::f64::consts::FRAC_PI_2,
            JointKind::Revolute,
        ),
        r(0.154, 0.0, std::f64::consts::FRAC_PI_2, JointKind::Revolute),
        r(0.0, 0.0, 0.0, JointKind::Prismatic),
        r(0.0, 0.0, -std::f64::consts::FRAC_PI_2, JointKind::Revolute),
        r(0.0, 0.0, std::f64::consts::FRAC_PI_2, JointKind::Revolute),
        r(0.263, 0.0, 0.0, JointKind::Revolute),
    ];
    let links = [
        Inertia::from_components(
            9.29,
            [0.0, 0.0175, -0.1105],
            [0.276, 0.255, 0.071, 0.0, 0.0, 0.0],
        ),
        Inertia::from_components(
            5.01,
            [0.0, -1.054, 0.0],
            [0.108, 0.018, 0.100, 0.0, 0.0, 0.0],
        ),
        Inertia::from_components(4.25, [0.0, 0.0, -6.447], [2.51, 2.51, 0.006, 0.0, 0.0, 0.0]),
        Inertia::from_components(
            1.08,
            [0.0, 0.092, -0.054],
            [0.002, 0.001, 0.001, 0.0, 0.0, 0.0],
        ),
        Inertia::from_components(
            0.630,
            [0.0, 0.0, 0.566],
            [0.003, 0.003, 0.0004, 0.0, 0.0, 0.0],
        ),
        Inertia::from_components(
            0.51,
            [0.0, 0.0, 1.554],
            [0.013, 0.013, 0.0003, 0.0, 0.0, 0.0],
        ),
    ];
    ArmModel::from_dh(
        "rrprrr",
        DhConvention::Standard,
        &table,
        &links,
        &[(-10.0, 10.0); 6],
        &[Drive::ideal(); 6],
        Isometry3::identity(),
    )
    .unwrap()
}

pub(super) fn models() -> Vec<ArmModel> {
    let mut rng = Rng::new(7);
    let mut with_load = ArmModel::puma560();
    with_load
        .set_payload(Inertia::from_components(
            2.5,
            [0.01, -0.02, 0.08],
            [0.01, 0.012, 0.008, 0.001, 0.0, -0.002],
        ))
        .unwrap();
    vec![
        ArmModel::puma560(),
        with_load,
        rrprrr(),
        random_arm(&mut rng, 6),
        random_arm(&mut rng, 12),
        random_arm(&mut rng, 1),
    ]
}

fn id(model: &ArmModel, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
    let mut t = vec![0.0; model.dof()];
    inverse_dynamics(model, q, qd, qdd, &mut t).unwrap();
    t
}

fn mm(model: &ArmModel, q: &[f64]) -> Vec<f64> {
    let n = model.dof();
    let mut m = vec![0.0; n * n];
    mass_matrix(model, q, &mut m).unwrap();
    m
}

fn close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len());
    let scale = 1.0 + b.iter().fold(0.0f64, |s, x| s.max(x.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol * scale,
            "{what}[{i}]: {x} vs {y} (all: {a:?} vs {b:?})"
        );
    }
}

/// Random states for a model: positions within ±π (prismatic within ±0.5 m), velocities and
/// accelerations of a few units.
fn state(rng: &mut Rng, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    (
        rng.vec(n, -3.1, 3.1),
        rng.vec(n, -2.0, 2.0),
        rng.vec(n, -5.0, 5.0),
    )
}

#[test]
fn inverse_and_forward_dynamics_invert_each_other() {
    let mut rng = Rng::new(1);
    for model in models() {
        let n = model.dof();
        for _ in 0..200 {
            let (q, qd, tau) = state(&mut rng, n);
            let tau: Vec<f64> = tau.iter().map(|t| t * 10.0).collect();
            let mut a = vec![0.0; n];
            let mut c = vec![0.0; n];
            forward_dynamics_aba(&model, &q, &qd, &tau, &mut a).unwrap();
            forward_dynamics_cholesky(&model, &q, &qd, &tau, &mut c).unwrap();
            close(
                &id(&model, &q, &qd, &a),
                &tau,
                1e-10,
                &format!("{} rnea(aba)", model.name),
            );
            close(
                &id(&model, &q, &qd, &c),
                &tau,
                1e-10,
                &format!("{} rnea(chol)", model.name),
            );
            close(&a, &c, 1e-9, &format!("{} aba vs chol", model.name));
            let mut f = vec![0.0; n];
            forward_dynamics(&model, &q, &qd, &tau, &mut f).unwrap();
            close(&f, &c, 0.0, "forward_dynamics is the Cholesky route");
        }
    }
}

#[test]
fn mass_matrix_coriolis_and_gravity_rebuild_inverse_dynamics() {
    let mut rng = Rng::new(2);
    for model in models() {
        let n = model.dof();
        for _ in 0..200 {
            let (q, qd, qdd) = state(&mut rng, n);
            let m = mm(&model, &q);
            let (mut c, mut g) = (vec![0.0; n], vec![0.0; n]);
            coriolis(&model, &q, &qd, &mut c).unwrap();
            gravity(&model, &q, &mut g).unwrap();
            let sum: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| m[i * n + j] * qdd[j]).sum::<f64>() + c[i] + g[i])
                .collect();
            close(&sum, &id(&model, &q, &qd, &qdd), 1e-11, &model.name);
            close(
                &g,
                &id(&model, &q, &vec![0.0; n], &vec![0.0; n]),
                1e-13,
                "gravity = rnea(q, 0, 0)",
            );
        }
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_and_its_columns_are_rnea() {
    let mut rng = Rng::new(3);
    for mut model in models() {
        let n = model.dof();
        for _ in 0..100 {
            let q = rng.vec(n, -3.1, 3.1);
            let m = mm(&model, &q);
            let mat = nalgebra::DMatrix::from_row_slice(n, n, &m);
            assert!(
                (&mat - mat.transpose()).abs().max() <= 1e-14 * (1.0 + mat.abs().max()),
                "{} not symmetric",
                model.name
            );
            let eig = mat.clone().symmetric_eigenvalues();
            assert!(eig.min() > 0.0, "{}: eigenvalues {eig}", model.name);
            // Column j is the effort for a unit acceleration of joint j, with no gravity or velocity.
            let saved = model.gravity();
            model.set_gravity(Vector3::zeros()).unwrap();
            for j in 0..n {
                let mut e = vec![0.0; n];
                e[j] = 1.0;
                let col = id(&model, &q, &vec![0.0; n], &e);
                let mcol: Vec<f64> = (0..n).map(|i| m[i * n + j]).collect();
                close(&mcol, &col, 1e-13, "mass matrix column");
            }
            model.set_gravity(saved).unwrap();
        }
    }
}

/// Kinetic and potential energy from the forward kinematics alone: link velocities by central
/// differences of the link poses along `q̇`.
fn energies(model: &ArmModel, q: &[f64], qd: &[f64]) -> (f64, f64) {
    let n = model.dof();
    let h = 1e-6;
    let qp: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a + h * b).collect();
    let qm: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a - h * b).collect();
    let mut p0 = vec![Isometry3::identity(); n];
    let mut pp = vec![Isometry3::identity(); n];
    let mut pm = vec![Isometry3::identity(); n];
    let f0 = link_poses(model, q, &mut p0).expect("finite positions");
    let fp = link_poses(model, &qp, &mut pp).expect("finite positions");
    let fm = link_poses(model, &qm, &mut pm).expect("finite positions");
    let mut kinetic = 0.0;
    let mut potential = 0.0;
    let mut body =
        |pose0: &Isometry3<f64>, posep: &Isometry3<f64>, posem: &Isometry3<f64>, b: &Inertia| {
            let c0 = pose0 * nalgebra::Point3::from(b.com);
            let vc = (posep * nalgebra::Point3::from(b.com)
                - posem * nalgebra::Point3::from(b.com))
                / (2.0 * h);
            // Angular velocity in the base: skew part of Ṙ Rᵀ.
            let rd = (posep.rotation.to_rotation_matrix().into_inner()
                - posem.rotation.to_rotation_matrix().into_inner())
                / (2.0 * h);
            let r = pose0.rotation.to_rotation_matrix().into_inner();
            let w = rd * r.transpose();
            let omega = Vector3::new(
                w[(2, 1)] - w[(1, 2)],
                w[(0, 2)] - w[(2, 0)],
                w[(1, 0)] - w[(0, 1)],
            ) * 0.5;
            let iw = r * b.inertia * r.transpose();
            kinetic += 0.5 * b.mass * vc.norm_squared() + 0.5 * omega.dot(&(iw * omega));
            potential -= b.mass * model.gravity().dot(&c0.coords);
        };
    for i in 0..n {
        body(&p0[i], &pp[i], &pm[i], &model.joints()[i].link);
    }
    body(&f0, &fp, &fm, model.payload());
    (kinetic, potential)
}

#[test]
fn kinetic_energy_is_half_qd_m_qd() {
    let mut rng = Rng::new(4);
    for model in models() {
        let n = model.dof();
        for _ in 0..50 {
            let (q, qd, _) = state(&mut rng, n);
            let m = mm(&model, &q);
            let ke: f64 = 0.5
                * (0..n)
                    .map(|i| (0..n).map(|j| qd[i] * m[i * n + j] * qd[j]).sum::<f64>())
                    .sum::<f64>();
            let (kin, _) = energies(&model, &q, &qd);
            assert!(
                (ke - kin).abs() < 1e-7 * (1.0 + kin),
                "{}: {ke} vs {kin}",
                model.name
            );
        }
    }
}

#[test]
fn gravity_is_the_gradient_of_potential_energy() {
    let mut rng = Rng::new(5);
    for model in models() {
        let n = model.dof();
        for _ in 0..50 {
            let q = rng.vec(n, -3.1, 3.1);
            let mut g = vec![0.0; n];
            gravity(&model, &q, &mut g).unwrap();
            let h = 1e-6;
            let grad: Vec<f64> = (0..n)
                .map(|j| {
                    let mut qp = q.clone();
                    let mut qm = q.clone();
                    qp[j] += h;
                    qm[j] -= h;
                    (energies(&model, &qp, &vec![0.0; n]).1
                        - energies(&model, &qm, &vec![0.0; n]).1)
                        / (2.0 * h)
                })
                .collect();
            close(&g, &grad, 1e-7, &format!("{} gravity vs dV/dq", model.name));
        }
    }
}

#[test]
fn power_balance_holds_along_forward_dynamics() {
    // d/dt(½ q̇ᵀ M q̇) = q̇ᵀ(τ − g) when q̈ comes from forward dynamics: checks the Coriolis
    // terms against the time derivative of the mass matrix.
    let mut rng = Rng::new(6);
    for model in models() {
        let n = model.dof();
        for _ in 0..50 {
            let (q, qd, tau) = state(&mut rng, n);
            let mut qdd = vec![0.0; n];
            forward_dynamics(&model, &q, &qd, &tau, &mut qdd).unwrap();
            let h = 1e-6;
            let qp: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + h * b).collect();
            let qm: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a - h * b).collect();
            let (m, mp, mmn) = (mm(&model, &q), mm(&model, &qp), mm(&model, &qm));
            let mut dke = 0.0;
            for i in 0..n {
                for j in 0..n {
                    dke += qd[i] * m[i * n + j] * qdd[j]
                        + 0.5 * qd[i] * (mp[i * n + j] - mmn[i * n + j]) / (2.0 * h) * qd[j];
                }
            }
            let mut g = vec![0.0; n];
            gravity(&model, &q, &mut g).unwrap();
            let power: f64 = (0..n).map(|i| qd[i] * (tau[i] - g[i])).sum();
            let scale = 1.0 + power.abs() + dke.abs();
            assert!(
                (dke - power).abs() < 1e-6 * scale,
                "{}: {dke} vs {power}",
                model.name
            );
        }
    }
}

#[test]
fn payload_is_the_same_as_merging_it_into_the_last_link() {
    let mut rng = Rng::new(8);
    for base in models() {
        let n = base.dof();
        let load = Inertia::from_components(
            3.0,
            [0.02, 0.01, 0.1],
            [0.02, 0.03, 0.01, 0.002, -0.001, 0.0],
        );
        let mut held = base.clone();
        held.set_payload(load).unwrap();
        // `held` replaces the model's own payload, so merge into the bare last link.
        let mut merged = base.clone();
        merged
            .set_link(
                n - 1,
                base.joints()[n - 1]
                    .link
                    .combined(&load.transformed(base.flange())),
            )
            .unwrap();
        merged.set_payload(Inertia::zero()).unwrap();
        for _ in 0..50 {
            let (q, qd, qdd) = state(&mut rng, n);
            close(
                &id(&held, &q, &qd, &qdd),
                &id(&merged, &q, &qd, &qdd),
                1e-11,
                "payload rnea",
            );
            close(&mm(&held, &q), &mm(&merged, &q), 1e-11, "payload crba");
            let tau = id(&base, &q, &qd, &qdd);
            let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
            forward_dynamics_aba(&held, &q, &qd, &tau, &mut a).unwrap();
            forward_dynamics_aba(&merged, &q, &qd, &tau, &mut b).unwrap();
            close(&a, &b, 1e-9, "payload aba");
        }
        // And a payload changes the answer (the test can fail).
        let (q, qd, qdd) = state(&mut rng, n);
        let mut bare = base.clone();
        bare.set_payload(Inertia::zero()).unwrap();
        let d: f64 = id(&held, &q, &qd, &qdd)
            .iter()
            .zip(id(&bare, &q, &qd, &qdd))
            .map(|(a, b)| (a - b).abs())
            .sum();
        assert!(d > 1e-3, "payload had no effect");
    }
}

#[test]
fn armature_adds_to_the_mass_matrix_diagonal() {
    let mut rng = Rng::new(9);
    for model in models() {
        let n = model.dof();
        let arm: Vec<f64> = rng.vec(n, 0.0, 2.0);
        for _ in 0..50 {
            let (q, qd, tau) = state(&mut rng, n);
            let (mut a, mut c) = (vec![0.0; n], vec![0.0; n]);
            forward_dynamics_aba_with_armature(&model, &q, &qd, &tau, &arm, &mut a).unwrap();
            forward_dynamics_with_armature(&model, &q, &qd, &tau, &arm, &mut c).unwrap();
            close(&a, &c, 1e-9, "armature aba vs chol");
            // (M + diag(a)) q̈ + C q̇ + g = τ
            let rb = id(&model, &q, &qd, &a);
            let lhs: Vec<f64> = (0..n).map(|i| rb[i] + arm[i] * a[i]).collect();
            close(&lhs, &tau, 1e-10, "armature balance");
        }
    }
}

#[test]
fn external_wrenches_enter_through_the_jacobian_transpose() {
    // A wrench on link k changes τ by −Jₖᵀ w; check against the power it does: for any q̇,
    // q̇·Δτ = −(v·f + ω·n) with v the velocity of link k's origin and ω its angular velocity.
    let mut rng = Rng::new(10);
    for model in models() {
        let n = model.dof();
        for _ in 0..30 {
            let (q, qd, qdd) = state(&mut rng, n);
            let k = (rng.next_u64() % n as u64) as usize;
            let mut ext = vec![[0.0; 6]; n];
            for e in ext[k].iter_mut() {
                *e = rng.uniform(-10.0, 10.0);
            }
            let mut with = vec![0.0; n];
            inverse_dynamics_with_external_forces(&model, &q, &qd, &qdd, &ext, &mut with).unwrap();
            let without = id(&model, &q, &qd, &qdd);
            let h = 1e-6;
            let qp: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + h * b).collect();
            let qm: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a - h * b).collect();
            let (mut p0, mut pp, mut pm) = (
                vec![Isometry3::identity(); n],
                vec![Isometry3::identity(); n],
                vec![Isometry3::identity(); n],
            );
            link_poses(&model, &q, &mut p0).expect("finite positions");
            link_poses(&model, &qp, &mut pp).expect("finite positions");
            link_poses(&model, &qm, &mut pm).expect("finite positions");
            let v = (pp[k].translation.vector - pm[k].translation.vector) / (2.0 * h);
            let rd = (pp[k].rotation.to_rotation_matrix().into_inner()
                - pm[k].rotation.to_rotation_matrix().into_inner())
                / (2.0 * h);
            let w = rd * p0[k].rotation.to_rotation_matrix().into_inner().transpose();
            let omega = Vector3::new(
                w[(2, 1)] - w[(1, 2)],
                w[(0, 2)] - w[(2, 0)],
                w[(1, 0)] - w[(0, 1)],
            ) * 0.5;
            let e = &ext[k];
            let power =
                v.dot(&Vector3::new(e[0], e[1], e[2])) + omega.dot(&Vector3::new(e[3], e[4], e[5]));
            let dtau: f64 = (0..n).map(|i| qd[i] * (with[i] - without[i])).sum();
            assert!(
                (dtau + power).abs() < 1e-6 * (1.0 + power.abs()),
                "{}: {dtau} vs {}",
                model.name,
                -power
            );
        }
    }
}

#[test]
fn bad_input_gives_typed_errors() {
    let model = ArmModel::puma560();
    let z = [0.0; 6];
    let mut out = [0.0; 6];
    assert_eq!(
        inverse_dynamics(&model, &z[..5], &z, &z, &mut out),
        Err(DynamicsError::Length {
            what: "q",
            expected: 6,
            got: 5
        })
    );
    let mut bad = z;
    bad[3] = f64::NAN;
    assert!(matches!(
        inverse_dynamics(&model, &z, &bad, &z, &mut out),
        Err(DynamicsError::NotFinite {
            quantity: "qd",
            joint: 3,
            ..
        })
    ));
    bad[3] = f64::INFINITY;
    assert!(matches!(
        forward_dynamics(&model, &z, &z, &bad, &mut out),
        Err(DynamicsError::NotFinite {
            quantity: "tau",
            joint: 3,
            ..
        })
    ));
    assert!(matches!(
        gravity(&model, &bad, &mut out),
        Err(DynamicsError::NotFinite {
            quantity: "q",
            joint: 3,
            ..
        })
    ));
    let mut m = [0.0; 35];
    assert_eq!(
        mass_matrix(&model, &z, &mut m),
        Err(DynamicsError::Length {
            what: "m",
            expected: 36,
            got: 35
        })
    );
    assert!(matches!(
        forward_dynamics_with_armature(&model, &z, &z, &z, &bad, &mut out),
        Err(DynamicsError::NotFinite {
            quantity: "armature",
            joint: 3,
            ..
        })
    ));
    // A massless wrist: joint 5 of the PUMA carries nothing without its links.
    let mut hollow = model.clone();
    for j in 3..6 {
        hollow.set_link(j, Inertia::zero()).unwrap();
    }
    assert_eq!(
        forward_dynamics_aba(&hollow, &z, &z, &z, &mut out),
        Err(DynamicsError::Singular { joint: 5 })
    );
    assert!(matches!(
        forward_dynamics_cholesky(&hollow, &z, &z, &z, &mut out),
        Err(DynamicsError::Singular { .. })
    ));
    // Armature makes it solvable again.
    forward_dynamics_with_armature(&hollow, &z, &z, &z, &[0.1; 6], &mut out).unwrap();
    forward_dynamics_aba_with_armature(&hollow, &z, &z, &z, &[0.1; 6], &mut out).unwrap();
    // A model cannot hold a NaN: the setter refuses it, naming the joint and the quantity.
    let mut broken = model.clone();
    let mut nan_link = broken.joints()[2].link;
    nan_link.mass = f64::NAN;
    assert!(matches!(
        broken.set_link(2, nan_link),
        Err(crate::arm::ModelError::InvalidParameter {
            joint: 2,
            quantity: "mass",
            ..
        })
    ));
    assert_eq!(broken, model, "a refused change leaves the model as it was");
    // Finite inputs whose result overflows give an error, not an infinity.
    let fast = [0.0, 1e200, 0.0, 0.0, 0.0, 0.0];
    assert!(matches!(
        inverse_dynamics(&model, &z, &fast, &z, &mut out),
        Err(DynamicsError::NotFinite {
            quantity: "result",
            ..
        })
    ));
    // A link beyond the scale of arms is refused (it once reached the dynamics: 1e300 kg)
    let mut heavy = model.clone();
    assert!(matches!(
        heavy.set_link(
            5,
            Inertia::from_components(1e300, [0.0, 0.0, 1e5], [0.0; 6])
        ),
        Err(crate::arm::ModelError::InvalidParameter {
            joint: 5,
            quantity: "mass",
            ..
        })
    ));
    // An arm whose last joint sits so far out (finite, 1e160 m) that its link's inertia about
    // joint 1's axis would overflow the mass matrix is refused when it is built (it once reached
    // the dynamics, which named the entry: `check_matrix_finite`, tested below, still does for
    // whatever else might overflow)
    let mut joints = model.joints().to_vec();
    joints[5].placement.translation.vector.z = 1e160;
    assert!(matches!(
        crate::arm::ArmModel::new("far", joints, *model.flange(), model.gravity()),
        Err(crate::arm::ModelError::InvalidParameter {
            joint: 5,
            quantity: "placement",
            ..
        })
    ));
}

#[test]
fn a_non_finite_matrix_entry_is_named_by_row_and_column_in_any_stride() {
    for stride in [3, crate::MAX_DOF] {
        let mut m = vec![0.0; 3 * stride];
        m[stride + 2] = f64::INFINITY; // (1, 2)
        m[2 * stride] = f64::NAN; // (2, 0), later in row order
        assert_eq!(
            check_matrix_finite("mass matrix", &m, 3, stride),
            Err(DynamicsError::NotFiniteEntry {
                what: "mass matrix",
                row: 1,
                col: 2,
                value: f64::INFINITY
            })
        );
        // Past the leading block nothing is read.
        let mut clean = vec![0.0; 3 * stride];
        if stride > 3 {
            clean[3] = f64::NAN;
        }
        assert_eq!(
            check_matrix_finite("mass matrix", &clean, 3, stride),
            Ok(())
        );
        assert_eq!(
            DynamicsError::NotFiniteEntry {
                what: "mass matrix",
                row: 1,
                col: 2,
                value: f64::INFINITY
            }
            .to_string(),
            "mass matrix[1, 2] = inf is not finite"
        );
    }
}

#[test]
fn mass_matrix_and_bias_equals_the_two_separate_calls() {
    let mut rng = Rng::new(11);
    for model in models() {
        let n = model.dof();
        let zero = vec![0.0; n];
        for _ in 0..100 {
            let (q, qd, _) = state(&mut rng, n);
            let mut m = vec![f64::NAN; n * n];
            let mut bias = vec![f64::NAN; n];
            mass_matrix_and_bias(&model, &q, &qd, &mut m, &mut bias).unwrap();
            // `==` rather than the bits: RNEA without the q̈ term may leave a zero unsigned
            // where adding q̈ = +0 gives +0.
            assert_eq!(m, mm(&model, &q), "{} mass matrix", model.name);
            assert_eq!(bias, id(&model, &q, &qd, &zero), "{} bias", model.name);
            // With a wider row stride only the leading block is written.
            let stride = crate::MAX_DOF;
            let mut wide = vec![-7.0; stride * stride];
            let mut bias2 = vec![0.0; n];
            mass_matrix_and_bias_strided(&model, &q, &qd, &mut wide, stride, &mut bias2).unwrap();
            for r in 0..stride {
                for c in 0..stride {
                    let want = if r < n && c < n { m[r * n + c] } else { -7.0 };
                    assert_eq!(
                        wide[r * stride + c],
                        want,
                        "{} strided [{r},{c}]",
                        model.name
                    );
                }
            }
            assert_eq!(bias2, bias);
        }
    }
    let model = ArmModel::puma560();
    let mut m = vec![0.0; 35];
    let mut b = [0.0; 6];
    assert!(matches!(
        mass_matrix_and_bias(&model, &[0.0; 6], &[0.0; 6], &mut m, &mut b),
        Err(DynamicsError::Length { what: "m", .. })
    ));
    let mut m = vec![0.0; 36];
    assert!(matches!(
        mass_matrix_and_bias(
            &model,
            &[0.0; 6],
            &[f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0],
            &mut m,
            &mut b
        ),
        Err(DynamicsError::NotFinite {
            quantity: "qd",
            joint: 0,
            ..
        })
    ));
}

/// The chain-constant variants the controller's tick uses give the public functions' numbers
/// bit for bit, gravity on the same chain included (catches constants built from another
/// model or a payload missed, a gravity pass left with the velocity terms in).
#[test]
fn the_chain_constant_variants_equal_the_public_functions() {
    let mut rng = Rng::new(12);
    for model in models() {
        let n = model.dof();
        let c = ChainConst::new(&model);
        for _ in 0..50 {
            let (q, qd, qdd) = state(&mut rng, n);
            let mut m = vec![f64::NAN; n * n];
            mass_matrix_from(&model, &c, &q, &mut m).unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(&m),
                bits(&mm(&model, &q)),
                "{} mass matrix",
                model.name
            );
            let (mut tau, mut g) = (vec![f64::NAN; n], vec![f64::NAN; n]);
            inverse_dynamics_from(&model, &c, &q, &qd, &qdd, &mut tau, Some(&mut g)).unwrap();
            assert_eq!(
                bits(&tau),
                bits(&id(&model, &q, &qd, &qdd)),
                "{} inverse dynamics",
                model.name
            );
            let mut want = vec![0.0; n];
            gravity(&model, &q, &mut want).unwrap();
            assert_eq!(bits(&g), bits(&want), "{} gravity", model.name);
        }
        let mut tau = vec![0.0; n];
        let mut bad = vec![0.0; n];
        bad[n - 1] = f64::INFINITY;
        assert!(matches!(
            inverse_dynamics_from(&model, &c, &bad, &bad, &bad, &mut tau, None),
            Err(DynamicsError::NotFinite { quantity: "q", .. })
        ));
    }
}
