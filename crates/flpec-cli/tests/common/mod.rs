//! What every end-to-end test of the binary needs: run it, and a fresh folder of its own.

use std::path::PathBuf;
use std::process::{Command, Output};

/// Run `flpec` with `args` and collect its output.
pub fn flpec(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flpec"))
        .args(args)
        .output()
        .expect("runs the binary")
}

/// A folder under the system's temporary folder, unique to this test process and `name`,
/// emptied (removed) first; `create` makes it exist.
pub fn fresh_dir(suite: &str, name: &str, create: bool) -> PathBuf {
    let d = std::env::temp_dir().join(format!("flpec-{suite}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    if create {
        std::fs::create_dir_all(&d).unwrap();
    }
    d
}
