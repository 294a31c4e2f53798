//! Arbitrary text as a URDF: a model or a typed error, never a panic; a model that loads is valid.
#![no_main]

use armctl::arm::ArmModel;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    let Ok(text) = std::str::from_utf8(bytes) else { return };
    if let Ok(model) = ArmModel::from_urdf_str(text) {
        assert!(model.validate().is_ok());
        let q = vec![0.0; model.dof()];
        let _ = armctl::arm::flange_pose(&model, &q);
    }
});
