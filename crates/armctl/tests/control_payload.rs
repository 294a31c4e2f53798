//! Payload scale (issue 7, item 11): payloads λ = m/m_crit from 0 to 2.5, in air and in the
//! water tank, on a single move and a chain of two with a final velocity between them. The
//! adaptive controller completes every move; the same servo on the fixed nominal plan, without
//! the supervisor, lags further behind its plan and arrives less together once the load is past
//! critical — the paper's picture. The full grid is `benches/controllers.rs`.

use armctl::arm::ArmModel;
use armctl::experiment::compare::{
    critical_mass, nominal_plans, point_payload, standard_move_sets, water_tank, Contender,
    Scenario,
};
use armctl::sim::PlantConfig;

const Q0: [f64; 6] = [0.0, 0.3, -0.4, 0.0, 0.0, 0.0];

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn adaptive_completes_every_move_over_the_payload_scale() {
    let arm = ArmModel::vicarm();
    let sets = standard_move_sets(&arm, &Q0, &[1, 2], 7).unwrap();
    let (mut worst_fixed, mut worst_adaptive, mut spread_fixed, mut spread_adaptive) =
        (vec![], vec![], vec![], vec![]);
    let mut runs = 0;
    for set in &sets {
        let plans = nominal_plans(&arm, &Q0, set).unwrap();
        for water in [false, true] {
            let mut pc = PlantConfig::default();
            if water {
                pc.medium = Some(water_tank());
            }
            let mcrit = critical_mass(&arm, &pc, &plans).unwrap();
            assert!(mcrit > 0.0, "the nominal plan must be feasible unloaded");
            for (k, lambda) in [0.0, 0.5, 0.9, 1.5, 2.5].into_iter().enumerate() {
                let scn = Scenario {
                    arm: arm.clone(),
                    start: Q0.to_vec(),
                    moves: set.clone(),
                    payload: point_payload(lambda * mcrit),
                    plant: pc,
                    seed: 31 + k as u64,
                };
                let oracle = scn
                    .oracle()
                    .unwrap()
                    .expect("λ ≤ 2.5 is within what the arm can do");
                let (mut plant, start) = scn.plant().unwrap();
                let horizon = 2.0 * oracle.time + 1.0;
                let (a, _) = scn
                    .run(Contender::Adaptive, &oracle, &mut plant, &start, horizon)
                    .unwrap();
                assert!(
                    a.completed,
                    "λ {lambda}, water {water}, {} legs: {a:?}",
                    set.len()
                );
                assert!(a.final_error <= 1e-3);
                let (f, _) = scn
                    .run(Contender::FixedPlan, &oracle, &mut plant, &start, horizon)
                    .unwrap();
                assert_eq!(f.alarms, 0);
                if lambda > 1.0 {
                    worst_fixed.push(f.worst_tracking_error);
                    worst_adaptive.push(a.worst_tracking_error);
                    spread_fixed.push(f.arrival_spread.unwrap_or(f64::INFINITY));
                    spread_adaptive.push(a.arrival_spread.unwrap());
                }
                runs += 1;
            }
        }
    }
    assert_eq!(runs, 20);
    eprintln!("λ > 1: worst |E1| fixed {worst_fixed:?}\n           adaptive {worst_adaptive:?}\nspread fixed {spread_fixed:?}\n       adaptive {spread_adaptive:?}");
    assert!(median(worst_fixed.clone()) > 1.5 * median(worst_adaptive.clone()));
    assert!(median(spread_fixed) > median(spread_adaptive));
}
