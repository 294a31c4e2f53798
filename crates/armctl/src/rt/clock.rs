//! The monotonic clock in nanoseconds, and sleeping until an absolute deadline on it.

/// A time on the monotonic clock, ns from an arbitrary origin.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Instant(i64);

/// A span of time, ns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Nanos(i64);

impl Nanos {
    /// `s` seconds, to the nearest nanosecond.
    pub(crate) fn from_seconds(s: f64) -> Self {
        Self((s * 1e9).round() as i64)
    }
    /// `k` of this span.
    pub(crate) fn times(self, k: u64) -> Self {
        Self(self.0.saturating_mul(k as i64))
    }
}

impl Instant {
    /// This time plus `d`.
    pub(crate) fn after(self, d: Nanos) -> Self {
        Self(self.0.saturating_add(d.0))
    }
    /// Seconds from `earlier` to this time (negative where it is later).
    pub(crate) fn seconds_since(self, earlier: Instant) -> f64 {
        (self.0 - earlier.0) as f64 * 1e-9
    }
    /// How many of the deadlines `first`, `first + period`, … this time has reached.
    pub(crate) fn periods_past(self, first: Instant, period: Nanos) -> u64 {
        if self < first || period.0 <= 0 {
            0
        } else {
            ((self.0 - first.0) / period.0) as u64 + 1
        }
    }
}

#[cfg(target_os = "linux")]
mod imp {
    use super::Instant;

    fn timespec(t: Instant) -> libc::timespec {
        libc::timespec {
            tv_sec: (t.0 / 1_000_000_000) as libc::time_t,
            tv_nsec: (t.0 % 1_000_000_000) as libc::c_long,
        }
    }

    pub(crate) fn now() -> Instant {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: a valid out pointer; CLOCK_MONOTONIC always exists on Linux.
        unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
        Instant(i64::from(ts.tv_sec) * 1_000_000_000 + i64::from(ts.tv_nsec))
    }

    pub(crate) fn sleep_until(t: Instant) {
        let ts = timespec(t);
        loop {
            // SAFETY: a valid timespec; the remainder is not used with TIMER_ABSTIME.
            let r = unsafe {
                libc::clock_nanosleep(
                    libc::CLOCK_MONOTONIC,
                    libc::TIMER_ABSTIME,
                    &ts,
                    std::ptr::null_mut(),
                )
            };
            if r != libc::EINTR {
                return;
            }
        }
    }
}

#[cfg(not(target_os = "linux"))]
mod imp {
    use super::Instant;
    use std::sync::OnceLock;

    static ORIGIN: OnceLock<std::time::Instant> = OnceLock::new();

    pub(crate) fn now() -> Instant {
        Instant(
            ORIGIN
                .get_or_init(std::time::Instant::now)
                .elapsed()
                .as_nanos() as i64,
        )
    }

    pub(crate) fn sleep_until(t: Instant) {
        let left = t.0 - now().0;
        if left > 0 {
            std::thread::sleep(std::time::Duration::from_nanos(left as u64));
        }
    }
}

pub(crate) use imp::{now, sleep_until};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deadlines_passed_are_counted_from_the_first() {
        // catches: a count that misses the deadline met exactly, or counts one not yet reached
        let p = Nanos(1000);
        let first = Instant(5000);
        assert_eq!(Instant(4999).periods_past(first, p), 0);
        assert_eq!(Instant(5000).periods_past(first, p), 1);
        assert_eq!(Instant(5999).periods_past(first, p), 1);
        assert_eq!(Instant(7000).periods_past(first, p), 3);
        assert_eq!(Nanos::from_seconds(1e-3), Nanos(1_000_000));
    }

    #[test]
    fn sleeping_until_a_deadline_wakes_after_it() {
        // catches: a relative sleep taken for an absolute one (woken far too late or at once)
        let deadline = now().after(Nanos::from_seconds(2e-3));
        sleep_until(deadline);
        let late = now().seconds_since(deadline);
        assert!(late >= 0.0, "woke {late} s before the deadline");
        // a deadline already past returns at once
        let before = now();
        sleep_until(Instant(0));
        assert!(now().seconds_since(before) < 0.5);
    }
}
