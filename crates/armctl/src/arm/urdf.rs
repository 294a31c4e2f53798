//! URDF loading.
