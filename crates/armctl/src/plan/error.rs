//! Why a call was refused.

/// A refused call. Every variant names the joint (index from 0) and the value and bound it broke.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The problem has no joints (N = 0).
    #[error("joint {joint}: a plan needs at least one joint")]
    NoJoints {
        /// Always 0.
        joint: usize,
    },
    /// A runtime-sized problem has more joints than [`MAX_DOF`](crate::MAX_DOF).
    #[error("joint {joint}: a plan takes at most {max} joints, got {got}")]
    TooManyJoints {
        /// The first joint past the limit (= `max`).
        joint: usize,
        /// Joints asked for.
        got: usize,
        /// The largest number supported.
        max: usize,
    },
    /// An input is NaN or infinite (only position limits may be infinite).
    #[error("joint {joint}: {quantity} is {value}, not a finite number")]
    NotFinite {
        /// Joint index.
        joint: usize,
        /// Which input (e.g. "target_velocity").
        quantity: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A velocity or acceleration limit is zero or negative.
    #[error("joint {joint}: {quantity} is {value}; it must be positive")]
    NonPositiveLimit {
        /// Joint index.
        joint: usize,
        /// "max_velocity" or "max_acceleration".
        quantity: &'static str,
        /// The offending value (rad/s or rad/s²).
        value: f64,
    },
    /// A per-direction lower limit (`min_velocity` or `min_acceleration`) is zero or positive.
    #[error("joint {joint}: {quantity} is {value}; it must be negative")]
    NonNegativeLimit {
        /// Joint index.
        joint: usize,
        /// "min_velocity" or "min_acceleration".
        quantity: &'static str,
        /// The offending value (rad/s or rad/s²).
        value: f64,
    },
    /// The position range is empty (min_position > max_position).
    #[error("joint {joint}: min_position {min} is above max_position {max}")]
    EmptyRange {
        /// Joint index.
        joint: usize,
        /// Lower bound (rad or m).
        min: f64,
        /// Upper bound (rad or m).
        max: f64,
    },
    /// The target position lies outside the position range.
    #[error("joint {joint}: target position {value} is outside the range [{min}, {max}]")]
    TargetOutOfRange {
        /// Joint index.
        joint: usize,
        /// Target position (rad or m).
        value: f64,
        /// Lower bound (rad or m).
        min: f64,
        /// Upper bound (rad or m).
        max: f64,
    },
    /// The target velocity is beyond a velocity limit: above `max_velocity`, or below
    /// `min_velocity` (−`max_velocity` unless set).
    #[error("joint {joint}: target velocity {value} exceeds the velocity limit {bound}")]
    TargetVelocityOutOfReach {
        /// Joint index.
        joint: usize,
        /// Target velocity (rad/s or m/s).
        value: f64,
        /// The limit (rad/s or m/s).
        bound: f64,
    },
    /// A third-order target the limits cannot hold: a target acceleration beyond
    /// [`min_acceleration`, `max_acceleration`], or a target velocity and acceleration that
    /// the joint could only have come to from beyond a velocity limit (vf − af·|af|/(2·jerk)
    /// outside [`min_velocity`, `max_velocity`]).
    #[error("joint {joint}: {quantity} is {value}, beyond the limit {bound}")]
    TargetStateOutOfReach {
        /// Joint index.
        joint: usize,
        /// Which quantity: "target_acceleration" (rad/s²), "velocity before the target"
        /// (rad/s) or "target_acceleration on the velocity limit" (rad/s²; a target velocity
        /// on its limit with an acceleration pointing back inside, bound 0).
        quantity: &'static str,
        /// Its value.
        value: f64,
        /// The limit it passes.
        bound: f64,
    },
    /// The planned motion would leave the position range on its way (e.g. the overshoot that
    /// braking the start velocity forces).
    #[error("joint {joint}: the motion reaches position {value}, beyond the bound {bound}")]
    PathOutOfRange {
        /// Joint index.
        joint: usize,
        /// The extreme position the motion would reach (rad or m).
        value: f64,
        /// The bound it passes (rad or m).
        bound: f64,
    },
    /// The target velocity points against the displacement, or is non-zero with zero
    /// displacement: split the move into two calls (one to a point beyond, one back), or set
    /// `PlanOptions::reject_illogical` to false to have it overshoot and come back.
    #[error(
        "joint {joint}: illogical call: target velocity {target_velocity} with displacement \
         {displacement}; split the move into two calls"
    )]
    Illogical {
        /// Joint index.
        joint: usize,
        /// Target position minus start position (rad or m).
        displacement: f64,
        /// Target velocity (rad/s or m/s).
        target_velocity: f64,
    },
    /// A fixed duration was asked that the joint cannot take: shorter than its minimum, or in a
    /// blocked interval (it would have to reverse, or cannot arrive at all).
    #[error("joint {joint}: duration {value} s cannot be taken (minimum {bound} s, or blocked)")]
    InfeasibleDuration {
        /// Joint index.
        joint: usize,
        /// The asked duration (s).
        value: f64,
        /// The joint's minimum duration (s).
        bound: f64,
    },
    /// A number so large (or a limit so small) that the planner's arithmetic would overflow:
    /// magnitudes up to [`MAX_MAGNITUDE`](super::MAX_MAGNITUDE) and limits down to
    /// [`MIN_LIMIT`](super::MIN_LIMIT) are taken (rescale the units beyond them).
    #[error("joint {joint}: {quantity} is {value}, beyond the {bound} the planner takes; rescale the units")]
    OutOfScale {
        /// Joint index.
        joint: usize,
        /// Which input.
        quantity: &'static str,
        /// The value given.
        value: f64,
        /// The bound it broke.
        bound: f64,
    },
    /// The move cannot be resolved in f64 arithmetic: its distance is lost in rounding against
    /// its braking distance (v²/2a) at an extreme ratio of scales, or a ramp is shorter than the
    /// time resolution at the end of a very long plan, so no plan would end on the target.
    /// Rescale the units or split the move.
    #[error("joint {joint}: the plan would end at {quantity} {value:e}, not at the target's {bound:e}: off by {:e} where {allowed:e} is allowed; the move is beyond f64's resolution at its scale (rescale or split it)", (value - bound).abs())]
    PrecisionLoss {
        /// Joint index.
        joint: usize,
        /// The end quantity missed: "position" (rad or m) or "velocity" (rad/s or m/s).
        quantity: &'static str,
        /// Where the plan would end (rad or m; rad/s or m/s).
        value: f64,
        /// The target (rad or m; rad/s or m/s).
        bound: f64,
        /// The margin allowed (same unit): the relative accuracy at the profile's own scale
        /// plus what f64 time resolution costs at its end.
        allowed: f64,
    },
    /// Step one found no minimum-time profile for the joint: the closed forms lost the move in
    /// rounding (an extreme ratio of its distance, speeds and limits). Rescale the units or
    /// split the move.
    #[error("joint {joint}: no minimum-time profile found for a displacement of {displacement} from velocity {velocity} to {target_velocity}; rescale the units or split the move")]
    NoMinimumTime {
        /// Joint index.
        joint: usize,
        /// Target position minus the position after any brake (rad or m).
        displacement: f64,
        /// Start velocity after any brake (rad/s or m/s).
        velocity: f64,
        /// Target velocity (rad/s or m/s).
        target_velocity: f64,
    },
    /// An option of [`PlanOptions`](super::PlanOptions) is out of its range (it names no joint).
    #[error("option {name} is {value}; it must be a finite number above 0")]
    InvalidOption {
        /// The option's field name.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// The motion would last longer than [`MAX_DURATION`](super::MAX_DURATION): its samples
    /// could no longer be guaranteed finite (limits far too small for the move asked).
    #[error("joint {joint}: the motion would take {value} s, more than the {bound} s a plan may last; the limits are too small for the move")]
    DurationOverflow {
        /// Joint index.
        joint: usize,
        /// The duration found (s).
        value: f64,
        /// The longest plan (s).
        bound: f64,
    },
    /// More intermediate waypoints than [`MAX_WAYPOINTS`](super::MAX_WAYPOINTS).
    #[error("joint {joint}: a waypoint plan takes at most {max} waypoints, got {got}")]
    TooManyWaypoints {
        /// Always 0.
        joint: usize,
        /// Waypoints given.
        got: usize,
        /// The largest number taken.
        max: usize,
    },
    /// A waypoint's position or pass-through velocity has the wrong number of entries.
    #[error("waypoint {waypoint}: {quantity} has {got} entries for {expected} joints (joint {joint} is the first missing or extra)")]
    WaypointLength {
        /// The first joint missing or extra (the smaller of `got` and `expected`).
        joint: usize,
        /// Waypoint index (from 0).
        waypoint: usize,
        /// "position" or "velocity".
        quantity: &'static str,
        /// Entries given.
        got: usize,
        /// Entries expected (the problem's joint count).
        expected: usize,
    },
    /// A waypoint's position or pass-through velocity is NaN or infinite.
    #[error("waypoint {waypoint}, joint {joint}: {quantity} is {value}, not a finite number")]
    WaypointNotFinite {
        /// Joint index.
        joint: usize,
        /// Waypoint index (from 0).
        waypoint: usize,
        /// "position" or "velocity".
        quantity: &'static str,
        /// The offending value (rad or rad/s).
        value: f64,
    },
    /// A waypoint's position lies outside [`min_position`, `max_position`], or its fixed
    /// pass-through velocity outside [`min_velocity`, `max_velocity`].
    #[error("waypoint {waypoint}, joint {joint}: {quantity} {value} is beyond the bound {bound}")]
    WaypointOutOfRange {
        /// Joint index.
        joint: usize,
        /// Waypoint index (from 0).
        waypoint: usize,
        /// "position" or "velocity".
        quantity: &'static str,
        /// The offending value (rad or rad/s).
        value: f64,
        /// The bound it passes (rad or rad/s).
        bound: f64,
    },
}

/// The class of a [`PlanError`], for code that reacts to the class rather than the detail.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlanErrorKind {
    /// The numbers given cannot be planned with: not finite, a limit of the wrong sign, an empty
    /// range, beyond the planner's scale, or no joints.
    InvalidInput,
    /// A target, the path to it, or the time it needs is beyond what the limits allow.
    OutOfReach,
    /// The target velocity points against the displacement (chapter 5's *illogical* call).
    Illogical,
    /// A fixed duration was asked that the joint cannot take.
    InfeasibleDuration,
}

impl PlanErrorKind {
    /// The class as a short machine-readable string: "invalid_input", "out_of_reach",
    /// "illogical" or "infeasible_duration" (what the Python binding's `.kind` holds).
    pub fn as_str(self) -> &'static str {
        match self {
            PlanErrorKind::InvalidInput => "invalid_input",
            PlanErrorKind::OutOfReach => "out_of_reach",
            PlanErrorKind::Illogical => "illogical",
            PlanErrorKind::InfeasibleDuration => "infeasible_duration",
        }
    }
}

impl core::fmt::Display for PlanErrorKind {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl PlanError {
    /// The class of the refusal: bad input, a target or path beyond reach, an illogical call, or
    /// a fixed duration the joint cannot take.
    pub fn kind(&self) -> PlanErrorKind {
        match self {
            PlanError::NoJoints { .. }
            | PlanError::TooManyJoints { .. }
            | PlanError::NotFinite { .. }
            | PlanError::NonPositiveLimit { .. }
            | PlanError::NonNegativeLimit { .. }
            | PlanError::EmptyRange { .. }
            | PlanError::OutOfScale { .. }
            | PlanError::PrecisionLoss { .. }
            | PlanError::NoMinimumTime { .. }
            | PlanError::InvalidOption { .. }
            | PlanError::TooManyWaypoints { .. }
            | PlanError::WaypointLength { .. }
            | PlanError::WaypointNotFinite { .. } => PlanErrorKind::InvalidInput,
            PlanError::TargetOutOfRange { .. }
            | PlanError::TargetVelocityOutOfReach { .. }
            | PlanError::TargetStateOutOfReach { .. }
            | PlanError::PathOutOfRange { .. }
            | PlanError::DurationOverflow { .. }
            | PlanError::WaypointOutOfRange { .. } => PlanErrorKind::OutOfReach,
            PlanError::Illogical { .. } => PlanErrorKind::Illogical,
            PlanError::InfeasibleDuration { .. } => PlanErrorKind::InfeasibleDuration,
        }
    }

    /// The joint the error names (index from 0); `None` for an option out of range.
    pub fn joint(&self) -> Option<usize> {
        match *self {
            PlanError::NoJoints { joint }
            | PlanError::TooManyJoints { joint, .. }
            | PlanError::NotFinite { joint, .. }
            | PlanError::NonPositiveLimit { joint, .. }
            | PlanError::NonNegativeLimit { joint, .. }
            | PlanError::EmptyRange { joint, .. }
            | PlanError::OutOfScale { joint, .. }
            | PlanError::PrecisionLoss { joint, .. }
            | PlanError::NoMinimumTime { joint, .. }
            | PlanError::TargetOutOfRange { joint, .. }
            | PlanError::TargetVelocityOutOfReach { joint, .. }
            | PlanError::TargetStateOutOfReach { joint, .. }
            | PlanError::PathOutOfRange { joint, .. }
            | PlanError::Illogical { joint, .. }
            | PlanError::InfeasibleDuration { joint, .. }
            | PlanError::DurationOverflow { joint, .. }
            | PlanError::TooManyWaypoints { joint, .. }
            | PlanError::WaypointLength { joint, .. }
            | PlanError::WaypointNotFinite { joint, .. }
            | PlanError::WaypointOutOfRange { joint, .. } => Some(joint),
            PlanError::InvalidOption { .. } => None,
        }
    }

    /// The waypoint the error names (index from 0 into the waypoint list), for the refusals of
    /// [`plan_waypoints`](super::plan_waypoints) that concern one waypoint; `None` otherwise.
    pub fn waypoint(&self) -> Option<usize> {
        match *self {
            PlanError::WaypointLength { waypoint, .. }
            | PlanError::WaypointNotFinite { waypoint, .. }
            | PlanError::WaypointOutOfRange { waypoint, .. } => Some(waypoint),
            _ => None,
        }
    }
}
