//! The committed header is what cbindgen makes of the source now: a function, a struct field or
//! a doc comment changed without regenerating `include/armctl.h` fails here.
//! `ARMCTL_BLESS=1 cargo test -p armctl-capi --test header` rewrites it.

use std::path::Path;

#[test]
fn the_committed_header_is_current() {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config =
        cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(crate_dir)
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header")
        .write(&mut generated);
    let generated = String::from_utf8(generated).expect("UTF-8");
    let path = crate_dir.join("include/armctl.h");
    if std::env::var_os("ARMCTL_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("write the header");
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/armctl.h is not what cbindgen makes of the source; run `ARMCTL_BLESS=1 cargo test -p armctl-capi --test header` and commit it"
    );
}
