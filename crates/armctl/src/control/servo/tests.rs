use super::*;

fn st(p: f64, v: f64) -> JointState {
    JointState {
        position: p,
        velocity: v,
        acceleration: 0.0,
    }
}

fn one(options: ServoOptions, g: JointGains, tmax: f64) -> Servo {
    Servo::new(1e-3, &[g], &[tmax], &[f64::INFINITY], options)
}

const G: JointGains = JointGains {
    proportional: 100.0,
    integral: 50.0,
    derivative: 4.0,
};

/// The law term by term against a hand computation (catches a swapped gain, a sign error,
/// the I term integrating velocity instead of position error).
#[test]
fn strict_law_term_by_term() {
    let mut s = one(
        ServoOptions {
            integral: IntegralMode::Strict,
            ..Default::default()
        },
        G,
        1e9,
    );
    let mut out = [0.0];
    s.command(&[st(0.01, 0.5)], &[0.0], &[0.2], &[0.3], &mut out);
    // E1 = 0.01, E2 = 0.01·1e-3, ev = 0.3
    let want = 100.0 * 0.01 + 50.0 * 1e-5 + 4.0 * 0.3 + 0.3;
    assert!((out[0] - want).abs() < 1e-12, "{} vs {want}", out[0]);
    s.command(&[st(0.01, 0.5)], &[0.0], &[0.2], &[0.3], &mut out);
    let want = 100.0 * 0.01 + 50.0 * 2e-5 + 4.0 * 0.3 + 0.3;
    assert!((out[0] - want).abs() < 1e-12);
}

/// Coupled feedback: the PID terms mapped through the coupling matrix, row by row, the
/// feed-forward added after; without a matrix this tick, the terms as they are (catches the
/// matrix ignored, applied transposed, or applied to the feed-forward too).
#[test]
fn coupled_feedback_maps_the_terms_through_the_matrix() {
    let opts = ServoOptions {
        integral: IntegralMode::Strict,
        coupled_feedback: true,
        ..Default::default()
    };
    let g2 = JointGains {
        proportional: 40.0,
        integral: 0.0,
        derivative: 2.0,
    };
    let mut s = Servo::new(1e-3, &[G, g2], &[1e9, 1e9], &[f64::INFINITY; 2], opts);
    s.set_coupling(Some(&[1.0, 0.5, 0.2, 1.0]));
    let mut out = [0.0; 2];
    s.command(
        &[st(0.01, 0.5), st(-0.02, 0.1)],
        &[0.0, 0.0],
        &[0.2, 0.3],
        &[0.3, -0.7],
        &mut out,
    );
    let p0 = 100.0 * 0.01 + 50.0 * 1e-5 + 4.0 * 0.3;
    let p1 = 40.0 * -0.02 + 2.0 * -0.2;
    let want = [p0 + 0.5 * p1 + 0.3, 0.2 * p0 + p1 - 0.7];
    for i in 0..2 {
        assert!(
            (out[i] - want[i]).abs() < 1e-12,
            "joint {i}: {} vs {}",
            out[i],
            want[i]
        );
    }
    s.set_coupling(None);
    s.command(
        &[st(0.01, 0.5), st(-0.02, 0.1)],
        &[0.0, 0.0],
        &[0.2, 0.3],
        &[0.3, -0.7],
        &mut out,
    );
    let (p0, p1) = (
        100.0 * 0.01 + 50.0 * 2e-5 + 4.0 * 0.3,
        40.0 * -0.02 + 2.0 * -0.2,
    );
    assert!(
        (out[0] - (p0 + 0.3)).abs() < 1e-12 && (out[1] - (p1 - 0.7)).abs() < 1e-12,
        "{out:?}"
    );
}

/// The closing horizon: holding, an error the joint would close within the horizon at its
/// speed is not integrated; one it closes more slowly, one it is not closing (at rest, or
/// moving away), any error while a move runs and any in a fault's hold are (catches the
/// condition inverted, the horizon ignored, or the rule applied while moving or in a
/// fault's hold).
#[test]
fn holding_an_error_being_closed_is_not_integrated() {
    let opts = ServoOptions {
        integral: IntegralMode::Strict,
        integral_closing_horizon: 0.3,
        ..Default::default()
    };
    let mut out = [0.0];
    // (holding, error rad, speed rad/s) → integrated?
    for (holding, e, v, want) in [
        (true, 0.01, 0.05, false), // closes in 0.2 s
        (true, 0.01, 0.02, true),  // 0.5 s
        (true, 0.01, 0.0, true),   // stuck
        (true, 0.01, -0.05, true), // moving away
        (true, -0.01, -0.05, false),
        (false, 0.01, 0.05, true),
    ] {
        let mut s = one(opts, G, 1e9);
        s.set_holding(holding);
        s.command(&[st(e, 0.0)], &[0.0], &[v], &[0.0], &mut out);
        let integrated = s.double_integral(0) != 0.0;
        assert_eq!(
            integrated,
            want,
            "holding {holding}, error {e}, speed {v}: E2 = {}",
            s.double_integral(0)
        );
    }
    // a fault's hold integrates every error
    let mut s = one(opts, G, 1e9);
    s.set_holding(true);
    s.set_settling(false);
    s.command(&[st(0.01, 0.0)], &[0.0], &[0.05], &[0.0], &mut out);
    assert!(
        s.double_integral(0) != 0.0,
        "a fault's hold left an error unintegrated"
    );
}

/// The averaged double integral: H·E₁ at the first tick, the strict windowed integral once
/// the window is full (catches a mean that is not scaled, or a window that never forgets).
#[test]
fn averaged_double_integral_is_prompt_and_forgets() {
    let opts = ServoOptions {
        integral: IntegralMode::Averaged { horizon: 0.1 },
        ..Default::default()
    };
    let mut s = one(opts, G, 1e9);
    let mut out = [0.0];
    s.command(&[st(0.02, 0.0)], &[0.0], &[0.0], &[0.0], &mut out);
    assert!((s.double_integral(0) - 0.1 * 0.02).abs() < 1e-15);
    // 100 ticks of 0.02 then 100 of 0.01: the window holds only the last 100
    for _ in 1..100 {
        s.command(&[st(0.02, 0.0)], &[0.0], &[0.0], &[0.0], &mut out);
    }
    for _ in 0..100 {
        s.command(&[st(0.01, 0.0)], &[0.0], &[0.0], &[0.0], &mut out);
    }
    assert!(
        (s.double_integral(0) - 0.01 * 0.1).abs() < 1e-12,
        "{}",
        s.double_integral(0)
    );
}

/// Clamped at the limit, and no windup: after a long saturation the command leaves the
/// clamp as soon as the error changes sign (catches integrating while clamped).
#[test]
fn clamp_and_anti_windup() {
    let opts = ServoOptions {
        integral: IntegralMode::Strict,
        ..Default::default()
    };
    let mut s = one(opts, G, 2.0);
    let mut out = [0.0];
    for _ in 0..5000 {
        s.command(&[st(1.0, 0.0)], &[0.0], &[0.0], &[0.0], &mut out);
        assert_eq!(out[0], 2.0);
    }
    assert_eq!(s.saturation(0), 1.0);
    // the first tick in the clamp was integrated (it was not clamped before it), no more
    assert!(
        s.double_integral(0) <= 1.0 * 1e-3 + 1e-15,
        "{}",
        s.double_integral(0)
    );
    s.command(&[st(-0.03, 0.0)], &[0.0], &[0.0], &[0.0], &mut out);
    assert!(out[0] < 0.0, "{}", out[0]);
}

/// The torque-rate limit: a step of the reference that asks 100 N·m at once gets there 1 N·m
/// a tick (1000 N·m/s at 1 kHz), after the output averager too, and no error is integrated
/// while the limit holds the command back (catches a limit applied before the averager or
/// not at all, and windup behind it). Off (∞), the same servo gives the same bits as one
/// built without a limit.
#[test]
fn torque_rate_limit_ramps_and_does_not_wind_up() {
    let g = JointGains {
        proportional: 100.0,
        integral: 50.0,
        derivative: 0.0,
    };
    for smoothing in [Smoothing::Off, Smoothing::CommandOutput(3)] {
        let opts = ServoOptions {
            smoothing,
            ..Default::default()
        };
        let mut s = one(opts, g, 1e3).with_torque_rate(&[1000.0]);
        let mut out = [0.0];
        let mut last = 0.0;
        for k in 1..=50 {
            s.command(&[st(1.0, 0.0)], &[0.0], &[0.0], &[0.0], &mut out);
            assert!(
                (out[0] - last).abs() <= 1.0 + 1e-12,
                "{smoothing:?} tick {k}: step {}",
                out[0] - last
            );
            // the ask is ≥ 100 N·m: the limit holds it back every tick
            assert!(
                (out[0] - k as f64).abs() < 1e-9,
                "{smoothing:?} tick {k}: {}",
                out[0]
            );
            last = out[0];
        }
        // the first tick was integrated (nothing held it back before), no more
        assert!(
            s.double_integral(0) <= 1e-3 + 1e-15,
            "{smoothing:?}: {}",
            s.double_integral(0)
        );
    }
    let mut a = one(ServoOptions::default(), G, 2.0);
    let mut b = one(ServoOptions::default(), G, 2.0).with_torque_rate(&[f64::INFINITY]);
    let (mut oa, mut ob) = ([0.0], [0.0]);
    for k in 0..200 {
        let r = [st((k as f64 * 0.1).sin(), 0.3)];
        a.command(&r, &[0.01 * k as f64], &[0.2], &[0.0], &mut oa);
        b.command(&r, &[0.01 * k as f64], &[0.2], &[0.0], &mut ob);
        assert_eq!(oa[0].to_bits(), ob[0].to_bits(), "tick {k}");
    }
}

/// Realigning makes the next command equal the last exactly, then the offset fades with
/// the configured time constant (catches an offset that is not kept or never fades).
#[test]
fn bumpless_realign_and_fade() {
    let opts = ServoOptions {
        integral: IntegralMode::Strict,
        bumpless_time_constant: 0.02,
        ..Default::default()
    };
    let mut s = one(opts, JointGains { integral: 0.0, ..G }, 1e9);
    let mut out = [0.0];
    s.command(&[st(0.05, 0.0)], &[0.0], &[0.0], &[0.0], &mut out);
    let before = out[0];
    assert!((before - 5.0).abs() < 1e-12);
    s.realign();
    s.command(&[st(0.0, 0.0)], &[0.0], &[0.0], &[0.0], &mut out);
    assert_eq!(out[0], before);
    for _ in 0..20 {
        s.command(&[st(0.0, 0.0)], &[0.0], &[0.0], &[0.0], &mut out);
    }
    // the switch tick itself is the last command; each of the 20 ticks after it fades the
    // offset of 5 by exp(−1e-3/0.02)
    let want = 5.0 * (-20.0f64 * 1e-3 / 0.02).exp();
    assert!((out[0] - want).abs() < 1e-9, "{} vs {want}", out[0]);
}

/// Switching to holding hands the averaged term's value to the strict integrator and back,
/// so the command does not step (catches a reset integrator at arrival).
#[test]
fn holding_switch_keeps_the_term() {
    let opts = ServoOptions {
        integral: IntegralMode::Averaged { horizon: 0.05 },
        ..Default::default()
    };
    let mut s = one(opts, G, 1e9);
    let mut out = [0.0];
    for _ in 0..30 {
        s.command(&[st(0.01, 0.0)], &[0.0], &[0.0], &[0.0], &mut out);
    }
    let e2 = s.double_integral(0);
    s.set_holding(true);
    s.command(&[st(0.0, 0.0)], &[0.0], &[0.0], &[0.0], &mut out);
    assert!((s.double_integral(0) - e2).abs() < 1e-15);
    s.set_holding(false);
    s.command(&[st(0.0, 0.0)], &[0.0], &[0.0], &[0.0], &mut out);
    // a full window of e2/H each, one sample of 0 replaced the oldest
    let n = 50.0;
    let want = e2 * (n - 1.0) / n;
    assert!(
        (s.double_integral(0) - want).abs() < 1e-12,
        "{} vs {want}",
        s.double_integral(0)
    );
}

#[test]
fn smoothing_placements() {
    // on the velocity input: the D term sees the averaged velocity
    let opts = ServoOptions {
        integral: IntegralMode::Strict,
        smoothing: Smoothing::VelocityInput(1),
        ..Default::default()
    };
    let mut s = Servo::new(
        1e-3,
        &[JointGains {
            proportional: 0.0,
            integral: 0.0,
            derivative: 1.0,
        }],
        &[1e9],
        &[f64::INFINITY],
        opts,
    );
    let mut out = [0.0];
    s.command(&[st(0.0, 0.0)], &[0.0], &[0.0], &[0.0], &mut out);
    s.command(&[st(0.0, 0.0)], &[0.0], &[1.0], &[0.0], &mut out);
    assert!((out[0] + 0.5).abs() < 1e-15);
    // on the command output
    let opts = ServoOptions {
        integral: IntegralMode::Strict,
        smoothing: Smoothing::CommandOutput(1),
        ..Default::default()
    };
    let mut s = Servo::new(
        1e-3,
        &[JointGains {
            proportional: 0.0,
            integral: 0.0,
            derivative: 1.0,
        }],
        &[1e9],
        &[f64::INFINITY],
        opts,
    );
    s.command(&[st(0.0, 0.0)], &[0.0], &[0.0], &[0.0], &mut out);
    s.command(&[st(0.0, 1.0)], &[0.0], &[0.0], &[0.0], &mut out);
    assert!((out[0] - 0.5).abs() < 1e-15);
}
