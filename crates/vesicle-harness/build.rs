//! With the `reference` feature, link the embedded CPython with an rpath to the interpreter's
//! own libpython, so the binary never silently picks up another libpython3.11 on the system.
fn main() {
    #[cfg(feature = "reference")]
    pyo3_build_config::add_libpython_rpath_link_args();
}
