//! Link arguments of a Python extension module: on macOS the Python symbols are looked up
//! when the interpreter loads the module (`-undefined dynamic_lookup`); elsewhere nothing.

fn main() {
    pyo3_build_config::add_extension_module_link_args();
}
