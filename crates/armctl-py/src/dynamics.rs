//! Python bindings of `armctl::arm` rigid-body dynamics, as methods of `Arm`.
