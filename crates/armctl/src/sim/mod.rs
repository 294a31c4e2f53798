//! The simulated plant: rigid-body dynamics plus drives, friction, backlash, brakes, payload,
//! medium and sensors, advanced at a fixed step.
