//! A folder holds one run (issue 24): while one `flpec run` writes into a folder, a second one
//! into the same folder is refused at once (exit 2, naming the folder and the process that
//! holds it) and touches nothing; the first finishes whole.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{flpec, fresh_dir};

#[test]
fn a_second_run_into_a_busy_folder_is_refused_naming_the_holder() {
    let dir = fresh_dir("one-writer", "busy", false);
    let d = dir.to_string_lossy().into_owned();
    // A 10 s scenario: long enough to be caught while it writes.
    let mut first = Command::new(env!("CARGO_BIN_EXE_flpec"))
        .args(["run", "air-supply", "--no-plots", "--quiet", "--out", &d])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    let holder = format!("pid {}:", first.id());
    let lock = dir.join(".flpec.lock");
    let t0 = Instant::now();
    while !std::fs::read_to_string(&lock).is_ok_and(|s| s.starts_with(&holder)) {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the first run takes its lock"
        );
        assert!(
            first.try_wait().unwrap().is_none(),
            "the first run is still running"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    let second = flpec(&["run", "closed-loop", "--no-plots", "--quiet", "--out", &d]);
    let still_running = first.try_wait().unwrap().is_none();
    let err = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(2), "{err}");
    assert!(err.contains(&d), "names the folder: {err}");
    assert!(err.contains(&holder), "names the holder: {err}");
    assert!(
        err.contains("flpec run air-supply"),
        "and its command: {err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    let out = first.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["scenario"], "air-supply", "the first run's summary");
    assert_eq!(summary["complete"], true);
    if still_running {
        // Refused while the first was writing: and the trace is the first run's alone (its
        // header has the reservoir column closed-loop lacks).
        let trace = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
        assert!(trace.lines().next().unwrap().contains("p_reservoir_pa"));
    }
    // Free again once the first has finished.
    let third = flpec(&["run", "closed-loop", "--no-plots", "--quiet", "--out", &d]);
    assert!(
        third.status.success(),
        "{}",
        String::from_utf8_lossy(&third.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A file-size limit (`ulimit -f`) is a write failure like a full disk: exit 1 naming the file,
/// `summary.json` saying incomplete with the reason, not a process killed by SIGXFSZ with its
/// outputs left "running".
#[cfg(unix)]
#[test]
fn a_file_size_limit_is_a_write_failure_not_a_kill() {
    let dir = fresh_dir("one-writer", "xfsz", false);
    let o = Command::new("sh")
        .args([
            "-c",
            "ulimit -f 20; exec \"$0\" run closed-loop --no-plots --quiet --out \"$1\"",
            env!("CARGO_BIN_EXE_flpec"),
            &dir.to_string_lossy(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("trace.csv: File too large"), "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["complete"], false);
    assert!(summary["failure"]
        .as_str()
        .unwrap()
        .contains("File too large"));
    let _ = std::fs::remove_dir_all(&dir);
}
