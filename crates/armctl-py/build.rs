fn main() {
    // Test binaries of this crate must find the same libpython the interpreter uses.
    pyo3_build_config::add_libpython_rpath_link_args();
}
