//! A rigid body's mass properties, and the bounds a model's bodies are checked against.

use super::*;

/// Mass properties of a rigid body.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Inertia {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the body's frame, m.
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass, in the body's frame's axes, kg·m².
    pub inertia: Matrix3<f64>,
}

impl Inertia {
    /// A body with no mass.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }

    /// From mass (kg), centre of mass (m) and the six inertia components about the centre of
    /// mass (kg·m²) in the order `[Ixx, Iyy, Izz, Ixy, Iyz, Ixz]`.
    pub fn from_components(mass: f64, com: [f64; 3], i: [f64; 6]) -> Self {
        let [ixx, iyy, izz, ixy, iyz, ixz] = i;
        Self {
            mass,
            com: Vector3::from(com),
            inertia: Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz),
        }
    }

    /// The same body described in another frame: `to_new` maps this body's frame into the new one.
    pub fn transformed(&self, to_new: &Isometry3<f64>) -> Self {
        let r = to_new.rotation.to_rotation_matrix();
        Self {
            mass: self.mass,
            com: to_new.transform_point(&self.com.into()).coords,
            inertia: r.matrix() * self.inertia * r.matrix().transpose(),
        }
    }

    /// Two bodies rigidly joined, both described in the same frame.
    pub fn combined(&self, other: &Inertia) -> Self {
        let m = self.mass + other.mass;
        if m <= 0.0 {
            // Massless: rotational inertias still add (a massless body may carry pure inertia).
            return Self {
                mass: 0.0,
                com: Vector3::zeros(),
                inertia: self.inertia + other.inertia,
            };
        }
        let c = (self.com * self.mass + other.com * other.mass) / m;
        let shift = |body: &Inertia| {
            let d = body.com - c;
            body.inertia + body.mass * (Matrix3::identity() * d.dot(&d) - d * d.transpose())
        };
        Self {
            mass: m,
            com: c,
            inertia: shift(self) + shift(other),
        }
    }
}

/// A load held at the flange. The model's controller may or may not be told of it; the plant
/// always feels it.
pub type Payload = Inertia;

/// Heaviest link or payload a model takes, kg: ten tonnes, beyond any arm's. Past the scale
/// of arms, inertias dwarf the rotors' by so much that the mass matrix cannot be factored in
/// f64 (a payload of 1e100 kg·m² made the plant's step fail on rounding).
pub const MAX_MASS: f64 = 1e4;
/// Farthest a link's or payload's centre of mass may lie from its frame, m.
pub const MAX_COM_DISTANCE: f64 = 100.0;
/// Largest entry of a link's or payload's inertia tensor, kg·m².
pub const MAX_INERTIA: f64 = 1e4;

pub(super) fn check_inertia(b: &Inertia) -> Result<(), (&'static str, f64, &'static str)> {
    if !b.mass.is_finite() || b.mass < 0.0 {
        return Err(("mass", b.mass, "must be finite and non-negative"));
    }
    if b.mass > MAX_MASS {
        return Err((
            "mass",
            b.mass,
            "is beyond the scale of an arm (at most 1e4 kg)",
        ));
    }
    for v in b.com.iter() {
        if !v.is_finite() {
            return Err(("centre of mass", *v, "must be finite"));
        }
        if v.abs() > MAX_COM_DISTANCE {
            return Err((
                "centre of mass",
                *v,
                "is beyond the scale of an arm (at most 100 m from its frame)",
            ));
        }
    }
    for v in b.inertia.iter() {
        if !v.is_finite() {
            return Err(("inertia", *v, "must be finite"));
        }
        if v.abs() > MAX_INERTIA {
            return Err((
                "inertia",
                *v,
                "is beyond the scale of an arm (entries at most 1e4 kg·m²)",
            ));
        }
    }
    if (b.inertia - b.inertia.transpose()).abs().max() > 1e-9 * (1.0 + b.inertia.abs().max()) {
        return Err((
            "inertia",
            b.inertia[(0, 1)] - b.inertia[(1, 0)],
            "must be symmetric",
        ));
    }
    let eig = b.inertia.symmetric_eigenvalues();
    let scale = 1e-12 * (1.0 + b.inertia.abs().max());
    for e in eig.iter() {
        if *e < -scale {
            return Err(("inertia", *e, "must be positive semi-definite"));
        }
    }
    // The triangle inequality on principal moments is not enforced: published tables (Corke's
    // PUMA 560 link 1, inertia only about one axis) break it and still describe the dynamics
    // of the chain correctly.
    Ok(())
}
