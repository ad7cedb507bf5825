//! `flpec run --record-samples` and `flpec replay`: the streams' headers, a replay of a run's
//! own samples equal to its commands byte for byte, settings that change the commands, and
//! malformed streams and settings refused with exit status 2.

mod common;

use common::{flpec, fresh_dir};

#[test]
fn a_replay_of_a_recorded_run_prints_its_commands() {
    let dir = fresh_dir("replay", "recorded", false);
    let d = dir.to_str().unwrap();
    let out = flpec(&[
        "run",
        "closed-loop",
        "--record-samples",
        "--no-plots",
        "--quiet",
        "--out",
        d,
        "--set",
        "simulation.t_end_s=0.3",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let samples = std::fs::read_to_string(dir.join("samples.csv")).unwrap();
    let commands = std::fs::read_to_string(dir.join("commands.csv")).unwrap();
    assert!(samples.starts_with("t_s,pc_pa,pe_pa,pp_pa,ps_pa\n0.0,"));
    assert!(commands.starts_with("t_s,injector_open,exhaust_open,spark\n0.0,1,0,0\n"));
    // One line per sample at 10 kHz over [0, 0.3) s, and the t_s columns equal.
    assert_eq!(samples.lines().count(), 3001);
    for (s, c) in samples.lines().zip(commands.lines()) {
        assert_eq!(s.split(',').next(), c.split(',').next());
    }
    // No reservoir sensor in closed-loop: ps_pa is empty on every line.
    assert!(samples.lines().skip(1).all(|l| l.ends_with(',')));
    assert!(
        commands.lines().any(|l| l.ends_with(",1")),
        "no spark in 0.3 s"
    );

    let stream = dir.join("samples.csv");
    let stream = stream.to_str().unwrap();
    let replay = flpec(&["replay", stream, "--controller", "iterative"]);
    assert!(
        replay.status.success(),
        "{}",
        String::from_utf8_lossy(&replay.stderr)
    );
    assert_eq!(String::from_utf8(replay.stdout).unwrap(), commands);
    // A setting that changes the first injection changes the commands.
    let changed = flpec(&[
        "replay",
        stream,
        "--controller",
        "iterative",
        "--set",
        "controller.initial_injection_s=0.03",
    ]);
    assert!(changed.status.success());
    assert_ne!(String::from_utf8(changed.stdout).unwrap(), commands);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_streams_and_settings_exit_2_naming_what_is_wrong() {
    let dir = fresh_dir("replay", "bad", true);
    let bad = dir.join("bad.csv");
    std::fs::write(
        &bad,
        "t_s,pc_pa,pe_pa,pp_pa,ps_pa\n0,1,2,3,4\n0.1,1,x2,3,4\n",
    )
    .unwrap();
    let good = dir.join("good.csv");
    std::fs::write(
        &good,
        "t_s,pc_pa,pe_pa,pp_pa,ps_pa\n0,101325,101325,101325,\n",
    )
    .unwrap();
    let (bad, good) = (bad.to_str().unwrap(), good.to_str().unwrap());
    for (args, expected) in [
        (
            vec!["replay", bad, "--controller", "iterative"],
            format!("{bad}:3: column 3 (pe_pa): 'x2' is not a number"),
        ),
        (
            vec!["replay", "/no/such.csv", "--controller", "on-demand"],
            "/no/such.csv: ".to_string(),
        ),
        (
            vec![
                "replay",
                good,
                "--controller",
                "iterative",
                "--set",
                "controller.timeout_s=20",
            ],
            "--set controller.timeout_s: iterative controller setting timeout_s = 20 is out of \
             range: allowed [10 sample_period_s, 10] s"
                .to_string(),
        ),
        (
            vec![
                "replay",
                good,
                "--controller",
                "on-demand",
                "--set",
                "controller.small_gain_s_per_pa=1e-8",
            ],
            "not a setting of the on-demand controller".to_string(),
        ),
    ] {
        let out = flpec(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(&expected), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
