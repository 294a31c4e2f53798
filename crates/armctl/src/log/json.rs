//! Numbers and events as text, into reused buffers (no allocation for numbers).

use crate::control::{Estimate, EventKind, FaultReason};
use core::mem::{size_of, MaybeUninit};

const FLOAT_TEXT: usize = size_of::<zmij::Buffer>();

/// A finite number in the shortest form that reads back to the same bits (`0.1`, `1e-7`,
/// `2.0`), appended. The text is copied as the whole formatting buffer, a fixed size (no call
/// to `memmove` for a few bytes: the loop writes some sixty numbers a tick).
#[inline]
fn finite(out: &mut Vec<u8>, v: f64) {
    // the commonest numbers of a log (a joint at rest, a command inside its limits) without
    // the general algorithm; the same text it gives
    if v == 0.0 {
        out.extend_from_slice(if v.is_sign_negative() {
            b"-0.0"
        } else {
            b"0.0"
        });
        return;
    }
    let mut b = zmij::Buffer::new();
    let base = (&raw const b) as usize;
    let (n, at_start) = {
        let s = b.format_finite(v);
        (s.len(), s.as_ptr() as usize == base)
    };
    out.reserve(FLOAT_TEXT);
    if at_start && n <= FLOAT_TEXT {
        let len = out.len();
        // SAFETY: the text is the first `n` bytes of `b` (checked above); `FLOAT_TEXT` bytes
        // from `b`'s start lie inside `b` and are copied as `MaybeUninit` into the spare
        // capacity reserved for them, of which only the `n` initialised ones are then counted.
        unsafe {
            core::ptr::copy_nonoverlapping(
                (&raw const b).cast::<MaybeUninit<u8>>(),
                out.spare_capacity_mut().as_mut_ptr(),
                FLOAT_TEXT,
            );
            out.set_len(len + n);
        }
    } else {
        out.extend_from_slice(b.format_finite(v).as_bytes());
    }
}

/// One number's text, formatted once for every file of a tick: the shortest form that reads
/// back to the same bits, in a fixed-size slot so that it is copied without a call.
#[derive(Clone, Copy)]
pub(crate) struct Slot {
    bytes: [MaybeUninit<u8>; FLOAT_TEXT],
    len: u8,
    finite: bool,
}

impl Slot {
    pub const EMPTY: Slot = Slot {
        bytes: [MaybeUninit::new(b'0'); FLOAT_TEXT],
        len: 1,
        finite: true,
    };

    #[inline]
    pub fn set(&mut self, v: f64) {
        if v == 0.0 {
            let t: &[u8] = if v.is_sign_negative() {
                b"-0.0"
            } else {
                b"0.0"
            };
            for (d, s) in self.bytes.iter_mut().zip(t) {
                *d = MaybeUninit::new(*s);
            }
            self.len = t.len() as u8;
            self.finite = true;
            return;
        }
        if !v.is_finite() {
            let t: &[u8] = if v.is_nan() {
                b"nan"
            } else if v > 0.0 {
                b"inf"
            } else {
                b"-inf"
            };
            for (d, s) in self.bytes.iter_mut().zip(t) {
                *d = MaybeUninit::new(*s);
            }
            self.len = t.len() as u8;
            self.finite = false;
            return;
        }
        let mut b = zmij::Buffer::new();
        let base = (&raw const b) as usize;
        let (n, at_start) = {
            let s = b.format_finite(v);
            (s.len(), s.as_ptr() as usize == base)
        };
        if at_start && n <= FLOAT_TEXT {
            // SAFETY: `b` is FLOAT_TEXT bytes long and its first `n` hold the text (checked
            // above); they are copied as `MaybeUninit`, of which only those `n` are ever read.
            unsafe {
                core::ptr::copy_nonoverlapping(
                    (&raw const b).cast::<MaybeUninit<u8>>(),
                    self.bytes.as_mut_ptr(),
                    FLOAT_TEXT,
                )
            };
            self.len = n as u8;
        } else {
            let s = b.format_finite(v).as_bytes();
            let n = s.len().min(FLOAT_TEXT);
            for (d, c) in self.bytes.iter_mut().zip(&s[..n]) {
                *d = MaybeUninit::new(*c);
            }
            self.len = n as u8;
        }
        self.finite = true;
    }

    /// Append the text as a CSV cell (non-finite numbers as `nan`, `inf`, `-inf`).
    #[inline]
    pub fn csv(&self, out: &mut Vec<u8>) {
        out.reserve(FLOAT_TEXT);
        let len = out.len();
        out.spare_capacity_mut()[..FLOAT_TEXT].copy_from_slice(&self.bytes);
        // SAFETY: the first `self.len` bytes of the slot are initialised (every setter writes
        // them) and were just copied into the reserved spare capacity.
        unsafe { out.set_len(len + self.len as usize) };
    }

    /// Append the text as a JSON number (non-finite numbers as `null`).
    #[inline]
    pub fn json(&self, out: &mut Vec<u8>) {
        if self.finite {
            self.csv(out);
        } else {
            out.extend_from_slice(b"null");
        }
    }
}

/// A finite number in the shortest form that reads back to the same bits (`0.1`, `1e-7`,
/// `2.0`); NaN and infinities as JSON's `null`.
#[inline]
pub(crate) fn f64_json(out: &mut Vec<u8>, v: f64) {
    if v.is_finite() {
        finite(out, v);
    } else {
        out.extend_from_slice(b"null");
    }
}

/// [`f64_json`] for a CSV cell: NaN and infinities as `nan`, `inf`, `-inf` (what numpy and
/// pandas read).
#[inline]
pub(crate) fn f64_csv(out: &mut Vec<u8>, v: f64) {
    if v.is_finite() {
        finite(out, v);
    } else if v.is_nan() {
        out.extend_from_slice(b"nan");
    } else if v > 0.0 {
        out.extend_from_slice(b"inf");
    } else {
        out.extend_from_slice(b"-inf");
    }
}

#[inline]
pub(crate) fn u64_text(out: &mut Vec<u8>, v: u64) {
    out.extend_from_slice(itoa::Buffer::new().format(v).as_bytes());
}

pub(crate) fn str_json(out: &mut Vec<u8>, s: &str) {
    let _ = serde_json::to_writer(&mut *out, s);
}

fn f64_array(out: &mut Vec<u8>, v: &[f64]) {
    out.push(b'[');
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            out.push(b',');
        }
        f64_json(out, *x);
    }
    out.push(b']');
}

fn bool_array(out: &mut Vec<u8>, v: &[bool]) {
    out.push(b'[');
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            out.push(b',');
        }
        out.extend_from_slice(if *x { b"true" } else { b"false" });
    }
    out.push(b']');
}

/// Writes `{"a":1,"b":[...]}` field by field.
struct Object<'a> {
    out: &'a mut Vec<u8>,
    first: bool,
}

impl<'a> Object<'a> {
    fn new(out: &'a mut Vec<u8>) -> Self {
        out.push(b'{');
        Self { out, first: true }
    }
    fn key(&mut self, k: &str) -> &mut Vec<u8> {
        if !self.first {
            self.out.push(b',');
        }
        self.first = false;
        str_json(self.out, k);
        self.out.push(b':');
        self.out
    }
    fn num(&mut self, k: &str, v: f64) -> &mut Self {
        let o = self.key(k);
        f64_json(o, v);
        self
    }
    fn int(&mut self, k: &str, v: u64) -> &mut Self {
        let o = self.key(k);
        u64_text(o, v);
        self
    }
    fn boolean(&mut self, k: &str, v: bool) -> &mut Self {
        let o = self.key(k);
        o.extend_from_slice(if v { b"true" } else { b"false" });
        self
    }
    fn text(&mut self, k: &str, v: &str) -> &mut Self {
        let o = self.key(k);
        str_json(o, v);
        self
    }
    fn nums(&mut self, k: &str, v: &[f64]) -> &mut Self {
        let o = self.key(k);
        f64_array(o, v);
        self
    }
    fn bools(&mut self, k: &str, v: &[bool]) -> &mut Self {
        let o = self.key(k);
        bool_array(o, v);
        self
    }
    fn end(&mut self) {
        self.out.push(b'}');
    }
}

/// The move an event names, if any.
pub(crate) fn event_move_id(kind: &EventKind) -> Option<u32> {
    match *kind {
        EventKind::Accepted { move_id, .. }
        | EventKind::Started { move_id, .. }
        | EventKind::Alarm { move_id, .. }
        | EventKind::Replan { move_id, .. }
        | EventKind::Arrival { move_id, .. }
        | EventKind::Stopping { move_id }
        | EventKind::PayloadEstimate { move_id, .. }
        | EventKind::Aborted { move_id, .. } => Some(move_id),
        EventKind::Fault {
            reason:
                FaultReason::MovePlanFailed { move_id, .. } | FaultReason::ReplanFailed { move_id, .. },
        } => Some(move_id),
        EventKind::Hover { .. } | EventKind::Fault { .. } | EventKind::Cleared => None,
    }
}

/// The joint an event names, if any.
pub(crate) fn event_joint(kind: &EventKind) -> Option<usize> {
    match *kind {
        EventKind::Alarm { joint, .. }
        | EventKind::Arrival { joint, .. }
        | EventKind::Aborted { joint, .. } => Some(joint),
        EventKind::Fault { reason } => reason.joint(),
        _ => None,
    }
}

/// The fields of an event other than its time, kind, move and joint, as a JSON object
/// appended to `out`; arrays hold the first `dof` joints. Units as
/// [`EventKind`](crate::control::EventKind) documents them: s, rad, rad/s, rad/s² (m for
/// a prismatic joint). A fault carries its `cause` (a snake-case name) and its `message`, as Python's `Event` does.
pub fn event_fields_json(kind: &EventKind, dof: usize, out: &mut Vec<u8>) {
    let n = dof.min(crate::MAX_DOF);
    let mut o = Object::new(out);
    match kind {
        EventKind::Accepted { time_to_go, .. } => {
            o.num("time_to_go", *time_to_go);
        }
        EventKind::Started {
            time_to_go,
            min_durations,
            ..
        } => {
            o.num("time_to_go", *time_to_go)
                .nums("min_durations", &min_durations[..n]);
        }
        EventKind::Alarm {
            integrated_error,
            limit,
            early,
            drive_saturated,
            estimate,
            estimate_used,
            eased,
            ..
        } => {
            o.num("integrated_error", *integrated_error)
                .num("limit", *limit)
                .boolean("early", *early)
                .boolean("drive_saturated", *drive_saturated);
            match estimate {
                Estimate::Slope(s) => o.num("slope", *s),
                Estimate::Speed(s) => o.num("speed", *s),
                Estimate::TimeScale(s) => o.num("time_scale", *s),
            };
            o.boolean("estimate_used", *estimate_used)
                .num("eased", *eased);
        }
        EventKind::Hover { duration } => {
            o.num("duration", *duration);
        }
        EventKind::Replan {
            old_time_to_go,
            new_time_to_go,
            max_velocity,
            max_acceleration,
            relaxed,
            final_velocity,
            ..
        } => {
            o.num("old_time_to_go", *old_time_to_go)
                .num("new_time_to_go", *new_time_to_go)
                .nums("max_velocity", &max_velocity[..n])
                .nums("max_acceleration", &max_acceleration[..n])
                .bools("relaxed", &relaxed[..n])
                .nums("final_velocity", &final_velocity[..n]);
        }
        EventKind::Arrival {
            position_error,
            velocity,
            ..
        } => {
            o.num("position_error", *position_error)
                .num("velocity", *velocity);
        }
        EventKind::Aborted { path_error, .. } => {
            o.num("path_error", *path_error);
        }
        EventKind::Fault { reason } => {
            o.text("cause", reason.name())
                .text("message", &reason.to_string());
            match *reason {
                FaultReason::TooManyReplans { alarms, max, .. } => {
                    o.int("alarms", alarms as u64).int("max", max as u64);
                }
                FaultReason::AtFloor { floor, .. } => {
                    o.num("floor", floor);
                }
                FaultReason::NoTorqueMargin { margin, .. } => {
                    o.num("margin", margin);
                }
                FaultReason::StaleMeasurement { age, limit } => {
                    o.num("age", age).num("limit", limit);
                }
                FaultReason::ImplausibleMeasurement { value, bound, .. } => {
                    o.num("value", value).num("bound", bound);
                }
                FaultReason::PositionJump { jump, expected, .. } => {
                    o.num("jump", jump).num("expected", expected);
                }
                FaultReason::TachometerDisagrees {
                    window,
                    tachometer,
                    encoder,
                    ..
                } => {
                    o.num("window", window)
                        .num("tachometer", tachometer)
                        .num("encoder", encoder);
                }
                FaultReason::MissedTicks { gap, bound } => {
                    o.num("gap", gap).num("bound", bound);
                }
                FaultReason::Stalled {
                    ticks,
                    pushed,
                    moved,
                    command,
                    ..
                } => {
                    o.int("ticks", ticks as u64)
                        .int("pushed", pushed as u64)
                        .num("moved", moved)
                        .num("command", command);
                }
                _ => {}
            }
        }
        EventKind::PayloadEstimate {
            mass,
            com,
            mass_std,
            ..
        } => {
            o.num("mass", *mass)
                .nums("com", com)
                .num("mass_std", *mass_std);
        }
        EventKind::Stopping { .. } | EventKind::Cleared => {}
    }
    o.end();
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fast copy writes exactly the shortest round-trip text, which parses back to the same
    /// bits, for numbers of every length (catches a copy of the wrong length or from the wrong
    /// place, and text beyond it counted into the row).
    #[test]
    fn numbers_read_back_to_their_bits() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut values = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            1e-7,
            1e21,
            1e300,
            -1.2345678901234567e-300,
            f64::MIN_POSITIVE,
            f64::MAX,
            5e-324,
            123456789.125,
        ];
        for _ in 0..20_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let v = f64::from_bits(state);
            if v.is_finite() {
                values.push(v);
            }
        }
        let mut out = Vec::new();
        for &v in &values {
            out.clear();
            out.extend_from_slice(b"x,");
            f64_json(&mut out, v);
            out.push(b',');
            let text = std::str::from_utf8(&out[2..out.len() - 1]).unwrap();
            assert_eq!(text, zmij::Buffer::new().format_finite(v));
            assert_eq!(
                text.parse::<f64>().unwrap().to_bits(),
                v.to_bits(),
                "{text}"
            );
            assert!(
                text.bytes()
                    .all(|c| c.is_ascii_digit() || b"-+.e".contains(&c)),
                "{text}"
            );
        }
        for &v in values.iter().chain(&[f64::NAN, f64::INFINITY, -0.0]) {
            let mut slot = Slot::EMPTY;
            slot.set(v);
            let (mut a, mut b, mut c) = (vec![b'x'], Vec::new(), Vec::new());
            slot.csv(&mut a);
            slot.json(&mut b);
            f64_csv(&mut c, v);
            assert_eq!(&a[1..], &c[..], "{v}");
            if v.is_finite() {
                assert_eq!(b, c);
            } else {
                assert_eq!(b, b"null");
            }
        }
        assert_eq!(
            FaultReason::TooManyReplans {
                joint: 1,
                alarms: 9,
                max: 8
            }
            .name(),
            "too_many_replans"
        );
        assert_eq!(
            FaultReason::StaleMeasurement {
                age: 0.1,
                limit: 0.005
            }
            .name(),
            "stale_measurement"
        );
        out.clear();
        f64_json(&mut out, f64::NAN);
        f64_csv(&mut out, f64::NAN);
        f64_csv(&mut out, f64::NEG_INFINITY);
        assert_eq!(out, b"nullnan-inf");
    }
}
