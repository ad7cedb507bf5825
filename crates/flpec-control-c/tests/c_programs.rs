//! The C test programs of `tests/c/`, compiled with the system C compiler (`cc`, or `$CC`)
//! against the committed header and the static library this test was built with, and run.

use std::path::{Path, PathBuf};
use std::process::Command;

/// `target/<profile>/`, where cargo put `libflpec_control_c.a` for this test.
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    // target/<profile>/deps/c_programs-<hash>
    exe.parent().unwrap().parent().unwrap().to_path_buf()
}

/// The static library cargo built with this test: `cargo build` puts it at
/// `target/<profile>/libflpec_control_c.a`, but `cargo test` leaves it in `deps/` under its
/// hash (it is built there for the test, not copied up). The newest of those is this build's.
fn static_library() -> PathBuf {
    let dir = profile_dir();
    let mut candidates = vec![dir.join("libflpec_control_c.a")];
    if let Ok(entries) = std::fs::read_dir(dir.join("deps")) {
        candidates.extend(
            entries
                .filter_map(|e| e.ok())
                .map(|e| e.path())
                .filter(|p| {
                    p.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(|n| n.starts_with("libflpec_control_c-") && n.ends_with(".a"))
                }),
        );
    }
    candidates
        .into_iter()
        .filter_map(|p| Some((std::fs::metadata(&p).ok()?.modified().ok()?, p)))
        .max()
        .map(|(_, p)| p)
        .unwrap_or_else(|| panic!("no libflpec_control_c.a in {} or its deps/", dir.display()))
}

fn compile_and_run(source: &str) -> String {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let lib = static_library();
    let exe = std::env::temp_dir().join(format!(
        "flpec-c-{}-{}",
        Path::new(source).file_stem().unwrap().to_str().unwrap(),
        std::process::id()
    ));
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let out = Command::new(&cc)
        .args(["-std=c11", "-O1", "-Wall", "-Wextra", "-Werror", "-I"])
        .arg(crate_dir.join("include"))
        .arg(crate_dir.join(source))
        .arg(&lib)
        .args(["-lpthread", "-ldl", "-lm", "-o"])
        .arg(&exe)
        .output()
        .unwrap_or_else(|e| panic!("{cc}: {e} (a C compiler is needed: apt-get install gcc)"));
    assert!(
        out.status.success(),
        "{cc} {source}:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = Command::new(&exe).output().unwrap();
    let _ = std::fs::remove_file(&exe);
    let stdout = String::from_utf8_lossy(&run.stdout).to_string();
    assert!(run.status.success(), "{source}: {stdout}");
    stdout
}

#[test]
fn two_instances_in_one_c_program_are_independent() {
    let out = compile_and_run("tests/c/instances.c");
    assert!(out.ends_with("ok\n"), "{out}");
}
