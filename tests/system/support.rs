//! Support for the system tests: the shared test support crate (real `skillbus` processes on
//! loopback, hub sessions, collectors, fixtures), under the name the tests use.

pub use skillbus_test_support::*;

use std::path::{Path, PathBuf};

/// The virtual environment's Python, set up by scripts/test.sh.
pub fn python() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    if let Some(p) = std::env::var_os("SKILLBUS_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = root.join(".venv/bin/python");
    if venv.exists() {
        return venv;
    }
    panic!(
        "the Python client test needs a Python with the packages of examples/python/requirements.txt: run scripts/test.sh \
         (it creates .venv), or set SKILLBUS_PYTHON to such an interpreter"
    );
}
