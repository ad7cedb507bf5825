//! `flpec fmu`: pack a scenario as an FMI 2.0 / 3.0 co-simulation FMU (a zip of
//! `modelDescription.xml`, the `flpec-fmu` shared library and the resolved scenario).
//!
//! The shared library is found, in order: `--lib PATH` (or `FLPEC_FMU_LIB`); else, when the
//! source workspace `flpec` was built from is still there and `cargo` runs, `cargo build -p
//! flpec-fmu` with `flpec`'s own profile into `<target>/fmu-lib` (a no-op when it is up to
//! date, so the FMU never carries a library older than the sources; its own folder because
//! it is built with the build machine's paths remapped, so the FMU names none); else `libflpec_fmu.so` next to
//! the `flpec` executable (an installed copy).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use clap::Args;

use flpec_fmu::describe::{mode_file, MODE_FILE, SCENARIO_FILE};
use flpec_fmu::{model_description, token, Fmi, Model, MODEL_IDENTIFIER};

use crate::{load, note, out, Exit};

/// The arguments of `flpec fmu`.
#[derive(Args)]
pub struct FmuArgs {
    /// A scenario file, or a built-in name (see `flpec list`).
    pub scenario: String,
    /// Override a key (repeatable): the FMU's parameters start at the resolved values.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// The FMI version: 2 (every importer reads it) or 3.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(2..=3))]
    pub fmi: u8,
    /// The bare plant and its sensors: the commands (injector_open, exhaust_open, spark)
    /// are Boolean inputs, the importer's controller closes the loop.
    #[arg(long)]
    pub plant_only: bool,
    /// The FMU to write [default: <scenario name>.fmu].
    #[arg(long, value_name = "FILE.fmu")]
    pub out: Option<PathBuf>,
    /// The flpec-fmu shared library to pack (or FLPEC_FMU_LIB) [default: see `flpec fmu --help`'s notes: built
    /// from the sources flpec came from, or found next to the flpec executable].
    #[arg(long, value_name = "PATH")]
    pub lib: Option<PathBuf>,
}

/// The library's file name as cargo writes it, and the FMU's binaries folder for the version.
fn platform(fmi: Fmi) -> Result<(&'static str, &'static str, &'static str), String> {
    let (file, ext) = if cfg!(target_os = "windows") {
        ("flpec_fmu.dll", "dll")
    } else if cfg!(target_os = "macos") {
        ("libflpec_fmu.dylib", "dylib")
    } else {
        ("libflpec_fmu.so", "so")
    };
    let arch = std::env::consts::ARCH;
    let os = std::env::consts::OS;
    let folder = match (fmi, arch, os) {
        (Fmi::V2, "x86_64", "linux") => "linux64",
        (Fmi::V2, "x86", "linux") => "linux32",
        (Fmi::V2, "x86_64", "macos") => "darwin64",
        (Fmi::V2, "x86_64", "windows") => "win64",
        (Fmi::V3, "x86_64", "linux") => "x86_64-linux",
        (Fmi::V3, "aarch64", "linux") => "aarch64-linux",
        (Fmi::V3, "x86_64", "macos") => "x86_64-darwin",
        (Fmi::V3, "aarch64", "macos") => "aarch64-darwin",
        (Fmi::V3, "x86_64", "windows") => "x86_64-windows",
        _ => {
            return Err(format!(
                "--fmi {}: FMI {} names no binaries folder for {arch}-{os}{}",
                if fmi == Fmi::V2 { 2 } else { 3 },
                if fmi == Fmi::V2 { "2.0" } else { "3.0" },
                if fmi == Fmi::V2 { " (use --fmi 3)" } else { "" }
            ))
        }
    };
    Ok((file, folder, ext))
}

/// The shared library to pack (see the module's notes).
fn find_library(given: Option<PathBuf>, file: &str) -> Result<PathBuf, Exit> {
    if let Some(p) = given {
        return if p.is_file() {
            Ok(p)
        } else {
            Err(Exit::Usage(format!(
                "--lib {}: no such file (the flpec-fmu shared library, {file})",
                p.display()
            )))
        };
    }
    let exe = std::env::current_exe()
        .map_err(|e| Exit::Failed(format!("cannot locate the flpec executable: {e}")))?;
    let exe_dir = exe.parent().unwrap_or(Path::new(".")).to_path_buf();
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let in_target = exe_dir
        .parent()
        .filter(|t| t.join("CACHEDIR.TAG").is_file());
    if let (Some(target_dir), true) = (in_target, workspace.join("Cargo.toml").is_file()) {
        let release = exe_dir.file_name().is_some_and(|n| n == "release");
        // Its own target folder, with the build machine's paths (the cargo registry's and
        // this workspace's, which panic messages name) remapped, so the FMU carries none.
        let lib_target = target_dir.join("fmu-lib");
        let workspace = workspace.canonicalize().unwrap_or(workspace);
        let cargo_home = std::env::var_os("CARGO_HOME")
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cargo")));
        let mut flags = vec![format!(
            "--remap-path-prefix={}=/flpec",
            workspace.display()
        )];
        if let Some(home) = cargo_home {
            flags.push(format!("--remap-path-prefix={}=/cargo", home.display()));
        }
        let mut cargo = Command::new(std::env::var_os("CARGO").unwrap_or("cargo".into()));
        cargo
            .env("CARGO_ENCODED_RUSTFLAGS", flags.join("\x1f"))
            .arg("build")
            .arg("--quiet")
            .arg("-p")
            .arg("flpec-fmu")
            .arg("--lib")
            .arg("--manifest-path")
            .arg(workspace.join("Cargo.toml"))
            .arg("--target-dir")
            .arg(&lib_target);
        if release {
            cargo.arg("--release");
        }
        note("flpec: building the FMU library (cargo build -p flpec-fmu; a no-op when up to date)");
        match cargo.output() {
            Ok(o) if o.status.success() => {
                let profile = if release { "release" } else { "debug" };
                return Ok(lib_target.join(profile).join(file));
            }
            Ok(o) => {
                let err = String::from_utf8_lossy(&o.stderr);
                let last = err
                    .lines()
                    .rev()
                    .find(|l| !l.trim().is_empty())
                    .unwrap_or("");
                return Err(Exit::Failed(format!(
                    "cargo build -p flpec-fmu failed: {last}"
                )));
            }
            Err(_) => {} // no cargo: an installed copy, below
        }
    }
    let beside = exe_dir.join(file);
    if beside.is_file() {
        return Ok(beside);
    }
    Err(Exit::Failed(format!(
        "cannot find the FMU library {file} next to {} (build it with `cargo build --release \
         -p flpec-fmu` and copy it there, or pass --lib PATH)",
        exe.display()
    )))
}

/// `flpec fmu`.
pub fn run(args: FmuArgs) -> Result<Exit, Exit> {
    let scenario = load(&args.scenario, &args.sets)?;
    let fmi = if args.fmi == 3 { Fmi::V3 } else { Fmi::V2 };
    let (file, folder, ext) = platform(fmi).map_err(Exit::Usage)?;
    let model = Model::new(&scenario, args.plant_only).map_err(|e| Exit::Usage(e.to_string()))?;
    let dest = args
        .out
        .unwrap_or_else(|| PathBuf::from(format!("{}.fmu", scenario.file_name())));
    let given = args
        .lib
        .or_else(|| std::env::var_os("FLPEC_FMU_LIB").map(PathBuf::from));
    let library = find_library(given, file)?;
    let binary = std::fs::read(&library)
        .map_err(|e| Exit::Failed(format!("{}: cannot read: {e}", library.display())))?;
    let scenario_text = scenario.to_toml();
    let guid = token(fmi, model.mode(), &scenario_text);
    let description = model_description(&model, fmi, &guid);
    let mode_text = mode_file(&model);
    let write = || -> Result<(), String> {
        let f = std::fs::File::create(&dest).map_err(|e| e.to_string())?;
        let mut zip = zip::ZipWriter::new(f);
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .unix_permissions(0o644);
        let entries: [(String, &[u8], u32); 4] = [
            ("modelDescription.xml".into(), description.as_bytes(), 0o644),
            (
                format!("binaries/{folder}/{MODEL_IDENTIFIER}.{ext}"),
                &binary,
                0o755,
            ),
            (
                format!("resources/{SCENARIO_FILE}"),
                scenario_text.as_bytes(),
                0o644,
            ),
            (
                format!("resources/{MODE_FILE}"),
                mode_text.as_bytes(),
                0o644,
            ),
        ];
        for (name, bytes, mode) in entries {
            zip.start_file(name, options.unix_permissions(mode))
                .map_err(|e| e.to_string())?;
            zip.write_all(bytes).map_err(|e| e.to_string())?;
        }
        zip.finish().map_err(|e| e.to_string())?;
        Ok(())
    };
    write().map_err(|e| Exit::Usage(format!("--out {}: cannot write: {e}", dest.display())))?;
    let count =
        |f: fn(&flpec_fmu::model::Role) -> bool| model.vars.iter().filter(|v| f(&v.role)).count();
    use flpec_fmu::model::Role;
    out(&format!(
        "{}: FMI {} co-simulation, {}: {} parameters, {} outputs, {} inputs\n",
        dest.display(),
        if fmi == Fmi::V2 { "2.0" } else { "3.0" },
        model.mode(),
        count(|r| matches!(r, Role::Parameter)),
        count(|r| matches!(r, Role::Output(_))),
        count(|r| matches!(r, Role::Input(_))),
    ))?;
    Ok(Exit::Ok)
}
