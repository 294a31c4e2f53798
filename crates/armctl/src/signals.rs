//! What a controller reads and writes, in joint space: fixed-capacity joint vectors, a
//! measurement with its time, and torque commands.
//!
//! This module is the neutral ground between whatever produces measurements and consumes
//! commands (the built-in plant in [`sim`](crate::sim), a MuJoCo model, real hardware) and the
//! controller in `control`. It depends on nothing else in the crate. Every type here is `Copy`,
//! holds at most [`MAX_DOF`] joints inline and never allocates, so it can cross a 1 kHz loop.
//!
//! Units: positions in rad (m for a prismatic joint), velocities in rad/s (m/s), efforts in N·m
//! (N), times in s.

use crate::MAX_DOF;
use core::ops::{Deref, DerefMut};

/// Why a signal could not be built.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum SignalError {
    /// More joints than [`MAX_DOF`], or none.
    #[error("{what}: {got} joints; between 1 and {max} are supported")]
    JointCount {
        /// Which signal.
        what: &'static str,
        /// Entries given.
        got: usize,
        /// The largest number supported ([`MAX_DOF`]).
        max: usize,
    },
    /// Two vectors that belong together have different lengths.
    #[error("{what} has {got} entries, {expected} were expected")]
    Length {
        /// Which signal.
        what: &'static str,
        /// Entries expected.
        expected: usize,
        /// Entries given.
        got: usize,
    },
}

/// One value per joint (rad, rad/s, N·m, … as its use says), up to [`MAX_DOF`] joints, stored
/// inline. Dereferences to a slice of exactly its joints.
#[derive(Clone, Copy, PartialEq)]
pub struct JointVector {
    dof: usize,
    values: [f64; MAX_DOF],
}

impl JointVector {
    /// `dof` zeros; an error when `dof` is 0 or above [`MAX_DOF`].
    pub fn zeros(dof: usize) -> Result<Self, SignalError> {
        if dof == 0 || dof > MAX_DOF {
            return Err(SignalError::JointCount {
                what: "joint vector",
                got: dof,
                max: MAX_DOF,
            });
        }
        Ok(Self {
            dof,
            values: [0.0; MAX_DOF],
        })
    }

    /// A copy of `values` (one entry per joint); an error when it is empty or longer than
    /// [`MAX_DOF`].
    pub fn from_slice(values: &[f64]) -> Result<Self, SignalError> {
        let mut v = Self::zeros(values.len())?;
        v.values[..values.len()].copy_from_slice(values);
        Ok(v)
    }

    /// The `N` values of an array, one per joint; `N` between 1 and [`MAX_DOF`] is checked when
    /// the program is compiled, so this cannot fail.
    pub const fn from_array<const N: usize>(values: [f64; N]) -> Self {
        const {
            assert!(
                N >= 1 && N <= MAX_DOF,
                "a joint vector holds between 1 and MAX_DOF joints"
            )
        };
        let mut store = [0.0; MAX_DOF];
        let mut i = 0;
        while i < N {
            store[i] = values[i];
            i += 1;
        }
        Self {
            dof: N,
            values: store,
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The joints' values.
    pub fn as_slice(&self) -> &[f64] {
        &self.values[..self.dof]
    }

    /// The joints' values, to change.
    pub fn as_mut_slice(&mut self) -> &mut [f64] {
        &mut self.values[..self.dof]
    }

    /// The whole inline store: the joints' values, then zeros up to [`MAX_DOF`].
    pub fn as_array(&self) -> &[f64; MAX_DOF] {
        &self.values
    }
}

impl Deref for JointVector {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        self.as_slice()
    }
}

impl DerefMut for JointVector {
    fn deref_mut(&mut self) -> &mut [f64] {
        self.as_mut_slice()
    }
}

impl core::fmt::Debug for JointVector {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_list().entries(self.as_slice()).finish()
    }
}

/// What a controller reads from an arm at one instant: the time the reading was taken and each
/// joint's measured position and velocity. Finiteness is not checked here: detecting a NaN or a
/// stale reading is the reader's job (the controller faults on one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Time the reading was taken, s.
    pub time: f64,
    /// Measured joint positions, rad (m).
    pub position: JointVector,
    /// Measured joint velocities, rad/s (m/s).
    pub velocity: JointVector,
}

impl Measurement {
    /// A reading taken at `time` (s) of `position` (rad, m) and `velocity` (rad/s, m/s); an error
    /// when the two lengths differ or are not between 1 and [`MAX_DOF`].
    pub fn new(time: f64, position: &[f64], velocity: &[f64]) -> Result<Self, SignalError> {
        let position = JointVector::from_slice(position)?;
        if velocity.len() != position.dof() {
            return Err(SignalError::Length {
                what: "velocity",
                expected: position.dof(),
                got: velocity.len(),
            });
        }
        Ok(Self {
            time,
            position,
            velocity: JointVector::from_slice(velocity)?,
        })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.position.dof()
    }
}

/// Joint efforts a controller commands, N·m (N for a prismatic joint), one per joint.
pub type Torques = JointVector;

/// The hardware interface: what a driver implements so that one control loop can run any arm —
/// the built-in plant ([`Plant`](crate::sim::Plant)), a robot over the network, or a vendor's
/// drives. A loop reads, runs the controller, writes, once a period:
///
/// ```
/// use armctl::arm::ArmModel;
/// use armctl::control::{Controller, ControllerConfig};
/// use armctl::signals::Robot;
/// use armctl::sim::{Plant, PlantConfig};
///
/// let arm = ArmModel::vicarm();
/// let mut robot = Plant::new(arm.clone(), PlantConfig::default(), 1)?;
/// let mut ctl = Controller::new(arm, ControllerConfig::default())?;
/// for k in 0..10 {
///     let reading = robot.read()?;
///     let torque = ctl.update(k as f64 * ctl.dt(), &reading)?;
///     robot.write(torque.as_slice())?;
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// `read` and `write` are the 1 kHz path: an implementation allocates nothing and does bounded
/// work in them (a network robot waits at most its configured timeout).
pub trait Robot {
    /// Why a call failed.
    type Error: std::error::Error;
    /// Number of joints.
    fn dof(&self) -> usize;
    /// The latest joint state, with the time it was taken (s, the robot's clock).
    fn read(&mut self) -> Result<Measurement, Self::Error>;
    /// Command `torque` (N·m, N for a prismatic joint; one per joint) for the next period.
    fn write(&mut self, torque: &[f64]) -> Result<(), Self::Error>;
    /// Whether the brakes hold the joints now (any joint's).
    fn brakes_engaged(&self) -> bool;
    /// Engage (`true`) or release the brakes.
    fn set_brakes(&mut self, engaged: bool) -> Result<(), Self::Error>;
    /// `periods` control periods went by with no new command (the loop missed its deadlines): a
    /// real robot goes on applying `last` (N·m) by itself, as its drives do, and needs nothing
    /// (the default); a simulated one is advanced that many periods.
    fn missed(&mut self, periods: u32, last: &[f64]) -> Result<(), Self::Error> {
        let _ = (periods, last);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_counts_outside_one_to_max_are_refused() {
        assert!(matches!(
            JointVector::zeros(0),
            Err(SignalError::JointCount { got: 0, .. })
        ));
        assert!(matches!(
            JointVector::from_slice(&[0.0; MAX_DOF + 1]),
            Err(SignalError::JointCount { got, .. }) if got == MAX_DOF + 1
        ));
        let v = JointVector::from_slice(&[1.0, -2.0, 3.5]).unwrap();
        assert_eq!(&*v, &[1.0, -2.0, 3.5]);
        assert_eq!(v.as_array()[3..], [0.0; MAX_DOF - 3]);
        const W: JointVector = JointVector::from_array([1.0, -2.0, 3.5]);
        assert_eq!(W, v);
    }

    #[test]
    fn a_measurement_needs_matching_lengths() {
        let e = Measurement::new(0.0, &[0.0, 1.0], &[0.0]).unwrap_err();
        assert_eq!(
            e,
            SignalError::Length {
                what: "velocity",
                expected: 2,
                got: 1
            }
        );
        let m = Measurement::new(0.25, &[0.1, 0.2], &[f64::NAN, 0.0]).unwrap();
        assert_eq!(m.dof(), 2);
        assert!(m.velocity[0].is_nan());
    }
}
