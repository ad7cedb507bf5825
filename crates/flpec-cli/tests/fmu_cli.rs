//! `flpec fmu` as a user meets it: what the FMU holds, and bad input refused with exit 2 and
//! one line. The library is given with `--lib` (a stand-in file): packing is tested here;
//! the library itself in crates/flpec-fmu/tests and, under fmpy, python/tests/test_fmu.py.

use std::io::Read;

mod common;
use common::{flpec, fresh_dir};

fn entries(path: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut z = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    (0..z.len())
        .map(|i| {
            let mut f = z.by_index(i).unwrap();
            let mut data = Vec::new();
            f.read_to_end(&mut data).unwrap();
            (f.name().to_string(), data)
        })
        .collect()
}

#[test]
fn the_fmu_holds_the_description_the_library_and_the_resolved_scenario() {
    let d = fresh_dir("fmu-test", "pack", true);
    let lib = d.join("stand-in.so");
    std::fs::write(&lib, b"\x7fELF stand-in").unwrap();
    for (fmi, folder) in [("2", "linux64"), ("3", "x86_64-linux")] {
        let out = d.join(format!("p{fmi}.fmu"));
        let o = flpec(&[
            "fmu",
            "closed-loop",
            "--fmi",
            fmi,
            "--plant-only",
            "--set",
            "piston.mass_kg=0.6",
            "--lib",
            lib.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let e = entries(&out);
        let names: Vec<&str> = e.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "modelDescription.xml",
                &format!("binaries/{folder}/flpec.so"),
                "resources/scenario.toml",
                "resources/flpec-fmu.toml"
            ]
        );
        assert_eq!(e[1].1, b"\x7fELF stand-in");
        let md = String::from_utf8(e[0].1.clone()).unwrap();
        assert!(md.contains(&format!("fmiVersion=\"{fmi}.0\"")));
        assert!(
            md.contains(r#"name="piston.mass_kg""#) && md.contains(r#"start="6e-1""#),
            "{md}"
        );
        assert!(md.contains(r#"name="spark""#) && md.contains(r#"causality="input""#));
        let scenario = String::from_utf8(e[2].1.clone()).unwrap();
        assert!(scenario.contains("mass_kg = 0.6"), "{scenario}");
        assert_eq!(e[3].1, b"mode = \"plant-only\"\n");
        let here = std::env::current_dir().unwrap();
        for (n, data) in &e {
            let text = String::from_utf8_lossy(data);
            assert!(
                !text.contains(here.to_str().unwrap()),
                "{n} names {}",
                here.display()
            );
        }
    }
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let d = fresh_dir("fmu-test", "bad", true);
    let out = d.join("x.fmu");
    let out = out.to_str().unwrap();
    for (args, key) in [
        (
            vec![
                "fmu",
                "closed-loop",
                "--set",
                "piston.mass_kg=1e9",
                "--out",
                out,
            ],
            "piston.mass_kg",
        ),
        (
            vec!["fmu", "closed-loop", "--fmi", "4", "--out", out],
            "--fmi",
        ),
        (
            vec!["fmu", "no-such-scenario", "--out", out],
            "no-such-scenario",
        ),
        (
            vec![
                "fmu",
                "closed-loop",
                "--lib",
                "/nonexistent/lib.so",
                "--out",
                out,
            ],
            "--lib",
        ),
    ] {
        let o = flpec(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
        assert!(stderr.contains(key), "{args:?}: {stderr}");
        assert!(!std::path::Path::new(out).exists());
    }
}
