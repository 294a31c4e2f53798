//! Online payload identification (`armctl::control::payload`): the regressor checked against
//! the dynamics it stands for (inverse dynamics with the payload less inverse dynamics without),
//! and the estimator fed load torques from that same difference along an excitation, holding
//! still, across a payload change, with noise, with bad inputs, and without allocating.

use armctl::arm::dynamics::{gravity, inverse_dynamics};
use armctl::arm::{flange_pose, ArmModel, Payload};
use armctl::control::payload::{payload_parameters, regressor, static_regressor, Regressor};
use armctl::control::{
    ParameterSet, PayloadError, PayloadEstimate, PayloadEstimator, PayloadEstimatorOptions,
    PAYLOAD_PARAMETERS,
};
use armctl::MAX_DOF;
use std::time::Instant;

use armctl_support::counting_alloc;

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;
use counting_alloc::allocations;

/// A small xorshift generator: the same numbers on every machine.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    /// Zero mean, unit variance (a sum of twelve uniforms less six).
    fn normal(&mut self) -> f64 {
        (0..12).map(|_| self.uniform()).sum::<f64>() - 6.0
    }
}

/// A physical random payload: a box of random size and mass, its centre of mass off the
/// flange, its axes turned at random.
fn random_payload(rng: &mut Rng) -> Payload {
    let m = rng.range(0.1, 5.0);
    let (a, b, c) = (
        rng.range(0.02, 0.3),
        rng.range(0.02, 0.3),
        rng.range(0.02, 0.3),
    );
    let d = nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(
        b * b + c * c,
        a * a + c * c,
        a * a + b * b,
    )) * (m / 12.0);
    let axis = nalgebra::Vector3::new(
        rng.range(-1.0, 1.0),
        rng.range(-1.0, 1.0),
        rng.range(-1.0, 1.0),
    );
    let r = nalgebra::Rotation3::new(axis * 2.0);
    let i = r.matrix() * d * r.matrix().transpose();
    let com = [
        rng.range(-0.2, 0.2),
        rng.range(-0.2, 0.2),
        rng.range(-0.2, 0.2),
    ];
    Payload::from_components(
        m,
        com,
        [
            i[(0, 0)],
            i[(1, 1)],
            i[(2, 2)],
            i[(0, 1)],
            i[(1, 2)],
            i[(0, 2)],
        ],
    )
}

/// `Y·φ` for the first `n` rows.
fn apply(y: &Regressor, phi: &[f64; PAYLOAD_PARAMETERS], n: usize) -> [f64; MAX_DOF] {
    let mut tau = [0.0; MAX_DOF];
    for j in 0..n {
        tau[j] = (0..PAYLOAD_PARAMETERS).map(|k| y[j][k] * phi[k]).sum();
    }
    tau
}

/// What `extra` at the flange adds to the efforts of `arm` (with whatever payload it has), by
/// inverse dynamics twice.
fn payload_torque(
    arm: &ArmModel,
    extra: &Payload,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> [f64; MAX_DOF] {
    let n = arm.dof();
    let mut with = arm.clone();
    with.set_payload(arm.payload().combined(extra)).unwrap();
    let (mut a, mut b) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
    inverse_dynamics(&with, q, qd, qdd, &mut a[..n]).unwrap();
    inverse_dynamics(arm, q, qd, qdd, &mut b[..n]).unwrap();
    core::array::from_fn(|j| a[j] - b[j])
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

// Catches a sign error, the centre of mass in the wrong frame, a missing Coriolis or
// centripetal term, gravity's sign, a wrong inertia column, a prismatic joint's column taken as
// a revolute one's (the Stanford arm), or a regressor that depends on the model's own payload.
#[test]
fn the_regressor_is_the_inverse_dynamics_difference() {
    let start = Instant::now();
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let mut worst: f64 = 0.0;
    for arm in [
        ArmModel::puma560(),
        ArmModel::vicarm(),
        ArmModel::stanford(),
    ] {
        let n = arm.dof();
        for case in 0..200 {
            let mut arm = arm.clone();
            if case % 2 == 1 {
                arm.set_payload(random_payload(&mut rng)).unwrap();
            }
            let q: Vec<f64> = (0..n).map(|_| rng.range(-2.0, 2.0)).collect();
            let qd: Vec<f64> = (0..n).map(|_| rng.range(-3.0, 3.0)).collect();
            let qdd: Vec<f64> = (0..n).map(|_| rng.range(-10.0, 10.0)).collect();
            let extra = random_payload(&mut rng);
            let mut y = [[0.0; PAYLOAD_PARAMETERS]; MAX_DOF];
            regressor(&arm, &q, &qd, &qdd, &mut y).unwrap();
            let got = apply(&y, &payload_parameters(&extra), n);
            let want = payload_torque(&arm, &extra, &q, &qd, &qdd);
            let err = max_abs(&(0..n).map(|j| got[j] - want[j]).collect::<Vec<_>>());
            let scale = max_abs(&want[..n]);
            assert!(
                err <= 1e-9 * scale,
                "{} case {case}: {:?} vs {:?}",
                arm.name,
                &got[..n],
                &want[..n]
            );
            worst = worst.max(err / scale);
            assert!(y[n..].iter().all(|row| row.iter().all(|&v| v == 0.0)));
        }
    }
    println!(
        "worst relative error {worst:.1e} ({:.2} s)",
        start.elapsed().as_secs_f64()
    );
}

// Catches a static regressor that keeps velocity or acceleration terms, gravity's sign, or a
// column for the centre of mass along gravity (which holding still cannot tell).
#[test]
fn holding_still_the_regressor_is_the_weight() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for arm in [
        ArmModel::puma560(),
        ArmModel::vicarm(),
        ArmModel::stanford(),
    ] {
        let n = arm.dof();
        for _ in 0..50 {
            let q: Vec<f64> = (0..n).map(|_| rng.range(-2.0, 2.0)).collect();
            let extra = random_payload(&mut rng);
            let mut y = [[0.0; PAYLOAD_PARAMETERS]; MAX_DOF];
            static_regressor(&arm, &q, &mut y).unwrap();
            let got = apply(&y, &payload_parameters(&extra), n);
            let mut with = arm.clone();
            with.set_payload(extra).unwrap();
            let (mut a, mut b) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
            gravity(&with, &q, &mut a[..n]).unwrap();
            gravity(&arm, &q, &mut b[..n]).unwrap();
            let scale = max_abs(&(0..n).map(|j| a[j] - b[j]).collect::<Vec<_>>());
            for j in 0..n {
                assert!(
                    (got[j] - (a[j] - b[j])).abs() <= 1e-9 * scale,
                    "{}: {:?}",
                    arm.name,
                    &got[..n]
                );
                // no rotational inertia, and no first moment along gravity
                assert!(y[j][4..].iter().all(|v| v.abs() <= 1e-12 * scale));
            }
            let down =
                flange_pose(&arm, &q).unwrap().rotation.inverse() * arm.gravity().normalize();
            for row in &y[..n] {
                let along: f64 = (0..3).map(|k| row[1 + k] * down[k]).sum();
                assert!(along.abs() <= 1e-12 * scale, "{along}");
            }
        }
    }
}

/// The PUMA 560 payload of the convergence tests: 2 kg at (0.02, −0.01, 0.05) m off the flange.
fn two_kilograms() -> Payload {
    Payload::from_components(2.0, [0.02, -0.01, 0.05], [0.0; 6])
}

/// The same with a body's inertia about its centre of mass: a box of about 8 × 7 × 9 cm.
fn two_kilogram_box() -> Payload {
    Payload::from_components(
        2.0,
        [0.02, -0.01, 0.05],
        [2.2e-3, 2.4e-3, 1.8e-3, 1e-4, -2e-4, 1.5e-4],
    )
}

/// The excitation at `t` (s): a sinusoid on each joint about a pose away from singularities.
fn excitation(t: f64) -> ([f64; 6], [f64; 6], [f64; 6]) {
    const Q0: [f64; 6] = [0.0, -0.6, 0.3, 0.2, 0.8, 0.0];
    const AMP: [f64; 6] = [0.5, 0.4, 0.5, 0.8, 0.8, 0.8];
    const HZ: [f64; 6] = [0.5, 0.7, 0.9, 1.1, 1.3, 1.5];
    const PHASE: [f64; 6] = [0.0, 1.3, 2.1, 0.4, 3.0, 1.7];
    let mut s = ([0.0; 6], [0.0; 6], [0.0; 6]);
    for j in 0..6 {
        let w = 2.0 * std::f64::consts::PI * HZ[j];
        let (sn, cs) = (w * t + PHASE[j]).sin_cos();
        s.0[j] = Q0[j] + AMP[j] * sn;
        s.1[j] = AMP[j] * w * cs;
        s.2[j] = -AMP[j] * w * w * sn;
    }
    s
}

/// Feed `e` at 1 kHz from `t0` for `ticks` ticks along the excitation, the load torques those
/// of `payload` with `noise` N·m of Gaussian noise on each joint.
fn feed(
    e: &mut PayloadEstimator,
    arm: &ArmModel,
    payload: &Payload,
    t0: f64,
    ticks: usize,
    noise: f64,
    rng: &mut Rng,
) {
    for k in 0..ticks {
        let t = t0 + k as f64 * 1e-3;
        let (q, qd, qdd) = excitation(t);
        let mut tau = payload_torque(arm, payload, &q, &qd, &qdd);
        for v in &mut tau[..6] {
            *v += noise * rng.normal();
        }
        e.update_at(arm, &q, &qd, &qdd, &tau[..6]).unwrap();
    }
}

fn errors(est: &PayloadEstimate, truth: &Payload) -> (f64, f64) {
    let dm = (est.mass - truth.mass).abs() / truth.mass;
    let dc = (nalgebra::Vector3::from(est.com) - truth.com).norm();
    (dm, dc)
}

// Catches a regressor or an update that converges to the wrong payload, or too slowly (a gain
// that is too small, forgetting applied per joint row, the prior weighted too heavily), and a
// four-parameter set that drops the point mass's second moments (0.9 % of the mass and 2.1 mm
// off here: the data of a point mass, or of the box with all ten, fit exactly, and must give
// the payload to 0.1 % and 0.5 mm, well inside 1 % and 2 mm).
#[test]
fn converges_on_an_excitation_in_150_ms() {
    let start = Instant::now();
    let arm = ArmModel::puma560();
    let mut rng = Rng(1);
    for (truth, parameters, mass_tol, com_tol) in [
        (two_kilograms(), ParameterSet::MassAndCentre, 1e-3, 5e-4),
        (two_kilogram_box(), ParameterSet::Full, 1e-3, 5e-4),
        // the box's own inertia, which four parameters cannot hold, shows as a small bias
        (two_kilogram_box(), ParameterSet::MassAndCentre, 0.02, 5e-3),
    ] {
        let mut e = PayloadEstimator::new(PayloadEstimatorOptions {
            parameters,
            ..Default::default()
        })
        .unwrap();
        feed(&mut e, &arm, &truth, 0.0, 150, 0.0, &mut rng);
        let est = e.estimate().expect("an estimate after 150 ms");
        let (dm, dc) = errors(&est, &truth);
        println!("{parameters:?}, inertia {:.1e} kg·m², noise-free, 150 ms: mass {dm:.1e} relative, com {dc:.1e} m", truth.inertia[(0, 0)]);
        assert!(dm < mass_tol && dc < com_tol, "{est:?}");
    }
    println!("({:.2} s)", start.elapsed().as_secs_f64());
}

// Catches an estimator that noise throws off (no averaging over the memory, a covariance
// update that loses positive definiteness), or standard deviations that do not reflect it.
#[test]
fn converges_with_noisy_torques() {
    let arm = ArmModel::puma560();
    let noise = 0.5;
    for (truth, parameters) in [
        (two_kilograms(), ParameterSet::MassAndCentre),
        (two_kilogram_box(), ParameterSet::Full),
    ] {
        let mut rng = Rng(0x1234_5678_9abc_def1);
        let mut e = PayloadEstimator::new(PayloadEstimatorOptions {
            parameters,
            torque_noise: noise,
            ..Default::default()
        })
        .unwrap();
        feed(&mut e, &arm, &truth, 0.0, 150, noise, &mut rng);
        let est = e.estimate().expect("an estimate after 150 ms");
        let (dm, dc) = errors(&est, &truth);
        println!(
            "{parameters:?}, {noise} N·m noise, 150 ms: mass {dm:.1e} relative (std {:.1e} kg), com {dc:.1e} m (std {:.1e} m)",
            est.mass_std,
            nalgebra::Vector3::from(est.com_std).norm()
        );
        assert!(dm < 0.05 && dc < 0.01, "{est:?}");
        // the reported spread is of the size of the error, not far under it
        assert!(
            (est.mass - truth.mass).abs() < 4.0 * est.mass_std,
            "{est:?}"
        );
        for k in 0..3 {
            assert!(
                (est.com[k] - truth.com[k]).abs() < 4.0 * est.com_std[k],
                "{est:?}"
            );
        }
    }
}

// Catches a static case that cannot find the mass (gravity left out, or its sign wrong), a
// covariance that winds up while the unexcited directions get no data, or a later pose's data
// that undo the earlier ones.
#[test]
fn holding_still_at_three_poses_finds_the_mass() {
    let arm = ArmModel::puma560();
    let truth = two_kilograms();
    let mut e = PayloadEstimator::new(PayloadEstimatorOptions::default()).unwrap();
    let poses = [
        [0.0, -0.6, 0.3, 0.2, 0.8, 0.0],
        [0.5, -0.2, 0.6, 1.2, -0.7, 0.4],
        [-0.4, -0.9, 0.1, -1.0, 1.3, 2.0],
    ];
    let zero = [0.0; 6];
    for q in &poses {
        let tau = payload_torque(&arm, &truth, q, &zero, &zero);
        for _ in 0..200 {
            e.update_at(&arm, q, &zero, &zero, &tau[..6]).unwrap();
        }
        let est = e.estimate().expect("the weight tells the mass");
        assert!((est.mass - truth.mass).abs() < 0.01 * truth.mass, "{est:?}");
    }
    let est = e.estimate().unwrap();
    let (dm, dc) = errors(&est, &truth);
    println!("three poses held: mass {dm:.2e} relative, com {dc:.2e} m");
    // the poses turn the flange, so each component of the centre of mass was seen
    assert!(dc < 2e-3, "{est:?}");
}

// Catches forgetting that does not act (λ ignored: the run without forgetting below stays
// near 1.2 kg), or an estimate that stays stuck after a change.
#[test]
fn follows_a_payload_change_within_300_ms() {
    let arm = ArmModel::puma560();
    let before = two_kilograms();
    let after = Payload::from_components(0.5, [-0.03, 0.02, 0.08], [0.0; 6]);
    let run = |options: PayloadEstimatorOptions| {
        let mut rng = Rng(7);
        let mut e = PayloadEstimator::new(options).unwrap();
        feed(&mut e, &arm, &before, 0.0, 500, 0.0, &mut rng);
        let est = e.estimate().unwrap();
        assert!(
            (est.mass - before.mass).abs() < 0.01 * before.mass,
            "{est:?}"
        );
        feed(&mut e, &arm, &after, 0.5, 300, 0.0, &mut rng);
        e.estimate().unwrap()
    };
    let est = run(PayloadEstimatorOptions::default());
    let (dm, dc) = errors(&est, &after);
    println!(
        "0.3 s after the change: mass {:.4} kg ({dm:.1e} relative), com {dc:.1e} m",
        est.mass
    );
    assert!(dm < 0.05 && dc < 0.02, "{est:?}");
    // without forgetting the old payload's data hold the estimate back
    let stuck = run(PayloadEstimatorOptions {
        forgetting: 1.0,
        ..Default::default()
    });
    println!("without forgetting: mass {:.3} kg", stuck.mass);
    assert!(stuck.mass > 0.8, "{stuck:?}");
}

// Catches a setting out of range that is let through (a NaN forgetting factor compares false
// both ways; a zero noise would divide by zero on a zero row), or an error that does not name
// the setting.
#[test]
fn bad_options_are_refused_by_name() {
    let d = PayloadEstimatorOptions::default();
    for (o, name) in [
        (
            PayloadEstimatorOptions {
                forgetting: 0.0,
                ..d
            },
            "forgetting",
        ),
        (
            PayloadEstimatorOptions {
                forgetting: -0.5,
                ..d
            },
            "forgetting",
        ),
        (
            PayloadEstimatorOptions {
                forgetting: 1.01,
                ..d
            },
            "forgetting",
        ),
        (
            PayloadEstimatorOptions {
                forgetting: f64::NAN,
                ..d
            },
            "forgetting",
        ),
        (
            PayloadEstimatorOptions {
                torque_noise: 0.0,
                ..d
            },
            "torque_noise",
        ),
        (
            PayloadEstimatorOptions {
                torque_noise: f64::INFINITY,
                ..d
            },
            "torque_noise",
        ),
        (
            PayloadEstimatorOptions {
                prior_mass_std: -1.0,
                ..d
            },
            "prior_mass_std",
        ),
        (
            PayloadEstimatorOptions {
                prior_mass_std: f64::NAN,
                ..d
            },
            "prior_mass_std",
        ),
        (
            PayloadEstimatorOptions {
                prior_mass_std: 1e7,
                ..d
            },
            "prior_mass_std",
        ),
        (
            PayloadEstimatorOptions {
                prior_first_moment_std: 0.0,
                ..d
            },
            "prior_first_moment_std",
        ),
        (
            PayloadEstimatorOptions {
                prior_first_moment_std: 1e-7,
                ..d
            },
            "prior_first_moment_std",
        ),
        (
            PayloadEstimatorOptions {
                prior_second_moment_std: f64::INFINITY,
                ..d
            },
            "prior_second_moment_std",
        ),
    ] {
        match PayloadEstimator::new(o) {
            Err(err @ PayloadError::InvalidOption { quantity, .. }) => {
                assert_eq!(quantity, name);
                assert!(err.to_string().starts_with(name), "{err}");
            }
            other => panic!("{name}: {other:?}"),
        }
    }
    assert!(PayloadEstimator::new(PayloadEstimatorOptions {
        forgetting: 1.0,
        ..d
    })
    .is_ok());
}

// Catches a NaN that reaches the estimate (a NaN torque would turn every parameter NaN for
// good), a sample half taken before the bad entry is found, or a length mismatch let through.
#[test]
fn nan_inputs_are_refused_and_leave_the_estimate_as_it_was() {
    let arm = ArmModel::puma560();
    let mut rng = Rng(3);
    let mut e = PayloadEstimator::new(PayloadEstimatorOptions::default()).unwrap();
    feed(&mut e, &arm, &two_kilograms(), 0.0, 100, 0.0, &mut rng);
    let (params, std, updates) = (e.parameters(), e.parameter_std(), e.updates());
    let (q, qd, qdd) = excitation(0.1);
    let mut y = [[0.0; PAYLOAD_PARAMETERS]; MAX_DOF];
    regressor(&arm, &q, &qd, &qdd, &mut y).unwrap();
    let tau = payload_torque(&arm, &two_kilograms(), &q, &qd, &qdd);
    let mut bad_tau = tau;
    bad_tau[5] = f64::NAN;
    assert!(matches!(
        e.update(&y[..6], &bad_tau[..6]),
        Err(PayloadError::NotFinite {
            quantity: "load torque",
            joint: 5,
            ..
        })
    ));
    let mut bad_y = y;
    bad_y[2][1] = f64::INFINITY;
    assert!(matches!(
        e.update(&bad_y[..6], &tau[..6]),
        Err(PayloadError::NotFinite {
            quantity: "regressor",
            joint: 2,
            ..
        })
    ));
    let mut bad_q = q;
    bad_q[0] = f64::NAN;
    assert!(matches!(
        e.update_at(&arm, &bad_q, &qd, &qdd, &tau[..6]),
        Err(PayloadError::NotFinite {
            quantity: "q",
            joint: 0,
            ..
        })
    ));
    assert!(matches!(
        e.update(&y[..6], &tau[..5]),
        Err(PayloadError::Length { .. })
    ));
    assert!(matches!(
        regressor(&arm, &q[..5], &qd, &qdd, &mut y),
        Err(PayloadError::Length {
            what: "q",
            expected: 6,
            got: 5
        })
    ));
    assert_eq!(e.parameters(), params);
    assert_eq!(e.parameter_std(), std);
    assert_eq!(e.updates(), updates);
    // and it goes on from there
    e.update(&y[..6], &tau[..6]).unwrap();
    assert!((e.estimate().unwrap().mass - 2.0).abs() < 0.02);
}

// Catches an estimate reported before the data say anything (no gravity and no motion: the
// rows are zero), one reported before the updates asked for, or a reset that keeps the past.
#[test]
fn no_estimate_before_the_data_tell_the_mass() {
    let mut arm = ArmModel::puma560();
    arm.set_gravity(nalgebra::Vector3::zeros()).unwrap();
    let q = [0.0, -0.6, 0.3, 0.2, 0.8, 0.0];
    let zero = [0.0; 6];
    let mut e = PayloadEstimator::new(PayloadEstimatorOptions::default()).unwrap();
    assert!(e.estimate().is_none());
    for _ in 0..1000 {
        e.update_at(&arm, &q, &zero, &zero, &zero).unwrap();
    }
    assert!(e.estimate().is_none(), "{:?}", e.estimate());
    let arm = ArmModel::puma560();
    let tau = payload_torque(&arm, &two_kilograms(), &q, &zero, &zero);
    let min = e.options().min_updates;
    e.reset();
    for k in 0..min {
        assert!(e.estimate().is_none(), "after {k} updates");
        e.update_at(&arm, &q, &zero, &zero, &tau[..6]).unwrap();
    }
    assert!(e.estimate().is_some());
    e.reset();
    assert!(
        e.estimate().is_none() && e.updates() == 0 && e.parameters() == [0.0; PAYLOAD_PARAMETERS]
    );
}

// Catches an allocation in the 1 kHz path: the regressor, an update (with the rows given or
// computed), the estimate.
#[test]
fn identification_does_not_allocate() {
    let arm = ArmModel::puma560();
    let truth = two_kilograms();
    let mut e = PayloadEstimator::new(PayloadEstimatorOptions {
        parameters: ParameterSet::Full,
        ..Default::default()
    })
    .unwrap();
    let mut torques = Vec::with_capacity(2000);
    for k in 0..2000 {
        let (q, qd, qdd) = excitation(k as f64 * 1e-3);
        torques.push(payload_torque(&arm, &truth, &q, &qd, &qdd));
    }
    let mut sink = 0.0;
    let before = allocations();
    let mut y = [[0.0; PAYLOAD_PARAMETERS]; MAX_DOF];
    for (k, tau) in torques.iter().enumerate() {
        let (q, qd, qdd) = excitation(k as f64 * 1e-3);
        if k % 2 == 0 {
            regressor(&arm, &q, &qd, &qdd, &mut y).unwrap();
            e.update(&y[..6], &tau[..6]).unwrap();
        } else {
            e.update_at(&arm, &q, &qd, &qdd, &tau[..6]).unwrap();
        }
        // a refused sample takes the same path without allocating
        let _ = e.update(&y[..6], &[f64::NAN; 6]);
        if let Some(est) = e.estimate() {
            sink += est.mass;
        }
    }
    let counted = allocations() - before;
    assert!(sink.is_finite());
    assert_eq!(counted, 0, "allocations in identification");
}
