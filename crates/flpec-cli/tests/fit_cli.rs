//! `flpec fit` from the command line: a worked example end to end, and bad input refused
//! with exit status 2 and one line naming the file or flag, never a panic.

use std::path::PathBuf;
use std::process::Command;

fn flpec() -> Command {
    Command::new(env!("CARGO_BIN_EXE_flpec"))
}

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

fn temp_dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("flpec-fit-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn fit_file_runs_end_to_end() {
    let out = temp_dir().join("injection");
    let o = flpec()
        .args(["fit", "--file"])
        .arg(repo("data/fit/injection.fit.toml"))
        .arg("--out")
        .arg(&out)
        .args(["--quiet", "--no-plots"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("fit.json").is_file());
    // fitted.toml is a scenario that `flpec run` takes as it is
    let o = flpec()
        .arg("check")
        .arg(out.join("fitted.toml"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn bad_input_exits_2_naming_the_place() {
    let d = temp_dir();
    let write = |name: &str, text: &str| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "--data".into(),
                write("a.csv", "time,pc_pa\n0,1e5\n").display().to_string(),
            ],
            "no `t_s` column",
        ),
        (
            vec![
                "--data".into(),
                write("b.csv", "t_s,pc_pa\n0,1e5\n0.01,NaN\n")
                    .display()
                    .to_string(),
            ],
            "line 3, column pc_pa",
        ),
        (
            vec![
                "--data".into(),
                write("c.csv", "t_s,pc_pa\n0.02,1e5\n0.01,1e5\n")
                    .display()
                    .to_string(),
            ],
            "strictly increasing",
        ),
        (
            vec![
                "--data".into(),
                write("d.csv", "t_s,pc_pa\n0,1e5\n0.5,1e5\n")
                    .display()
                    .to_string(),
            ],
            "outside the simulated span",
        ),
        (
            vec![
                "--data".into(),
                repo("data/fit/injection.csv").display().to_string(),
                "--signal".into(),
                "pe_pa".into(),
            ],
            "column pe_pa",
        ),
    ];
    for (extra, expected) in cases {
        let o = flpec()
            .args([
                "fit",
                "injection",
                "--param",
                "injector.cd_area_m2",
                "--quiet",
            ])
            .args(&extra)
            .arg("--out")
            .arg(d.join("o"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(expected), "{extra:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
    let data = repo("data/fit/injection.csv");
    for (param, expected) in [
        ("injector.no_such_m2", "no key `injector.no_such_m2`"),
        ("injector.cd_area_m2=7e-7:9e-7", "not inside the bounds"),
    ] {
        let o = flpec()
            .args(["fit", "injection", "--quiet", "--param", param, "--data"])
            .arg(&data)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{param}: {err}");
        assert!(err.contains(expected) && err.contains(param), "{err}");
    }
}
