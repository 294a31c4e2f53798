use super::*;

/// The fallback's search for a blocked interval's end, against the interval step one finds
/// (its end is the minimum time of another family of profiles: an independent computation).
/// A joint moving fast toward a target it can stop short of, to arrive still moving, has a
/// blocked interval for some distances. Catches a search that stops short of the end (a
/// duration no profile takes), steps past it, or finds nothing.
#[test]
fn the_end_of_a_blocked_interval_is_found_where_step_one_puts_it() {
    let mut seen = 0;
    for d in [1.5, 1.8, 2.1, 2.5, 3.0, 4.0] {
        let x = Joint3 {
            p0: 0.0,
            v0: 1.5,
            a0: 0.0,
            pf: d,
            vf: 1.0,
            af: 0.2,
            lim: Lim3 {
                vmax: 3.0,
                vmin: -3.0,
                amax: 1.0,
                amin: -1.0,
                j: 5.0,
            },
            pmin: f64::NEG_INFINITY,
            pmax: f64::INFINITY,
        };
        let b = braked(&x);
        let ds = joint::durations(b.v, b.a, x.pf - b.p, x.vf, x.af, &x.lim).unwrap();
        for &(lo, hi) in ds.blocked.iter().flatten() {
            let inside = 0.5 * (lo + hi);
            assert!(
                !takes(&x, &b, inside),
                "{d}: {inside} inside ({lo}, {hi}) is taken"
            );
            let end = blocked_end(&x, &b, inside).unwrap();
            // (a few 1e-9 early: the profile solve takes durations that close inside, its
            // limits' tolerance)
            assert!((end - hi).abs() <= 1e-8 * hi, "{d}: end {end} vs {hi}");
            assert!(takes(&x, &b, end));
            seen += 1;
        }
    }
    assert!(seen > 0, "no blocked interval among these distances");
}
