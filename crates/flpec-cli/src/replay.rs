//! `flpec replay STREAM.csv --controller iterative|on-demand`: a controller on the host over a
//! sample stream, the command stream on stdout (a thin shell over `flpec_sim::replay`).

use std::io::Write;
use std::path::PathBuf;

use clap::{Args, ValueEnum};

use flpec_sim::replay::{read_samples, replay, replay_settings, ControllerKind};

use super::Exit;

/// The controllers a stream can be replayed with.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum ControllerArg {
    /// The paper's law (settings of `closed-loop` unless --scenario says otherwise).
    Iterative,
    /// The pulse-pause controller (settings of `air-supply` unless --scenario says otherwise).
    OnDemand,
}

/// Run a controller over a sample stream (samples.csv); print the command stream.
#[derive(Args)]
pub struct ReplayArgs {
    /// The sample stream: `t_s,pc_pa,pe_pa,pp_pa,ps_pa`, as `flpec run --record-samples` writes it.
    stream: PathBuf,
    /// Which controller.
    #[arg(long, value_enum)]
    controller: ControllerArg,
    /// Override a controller setting: --set controller.small_gain_s_per_pa=5e-8 (repeatable,
    /// applied in order through the controller's by-name setter; other keys, such as
    /// sensors.sample_rate_hz, override the scenario).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// The scenario the settings come from [default: closed-loop for iterative, air-supply for
    /// on-demand].
    #[arg(long)]
    scenario: Option<String>,
}

/// `flpec replay`.
pub fn run(args: ReplayArgs) -> Result<Exit, Exit> {
    let kind = match args.controller {
        ControllerArg::Iterative => ControllerKind::Iterative,
        ControllerArg::OnDemand => ControllerKind::OnDemand,
    };
    let settings = replay_settings(kind, args.scenario.as_deref(), &args.sets)
        .map_err(|e| Exit::Usage(e.to_string()))?;
    let mut controller = settings
        .controller()
        .map_err(|e| Exit::Usage(e.to_string()))?;
    let samples = read_samples(&args.stream).map_err(|e| Exit::Usage(e.to_string()))?;
    let mut stdout = std::io::BufWriter::with_capacity(1 << 16, std::io::stdout().lock());
    replay(&mut controller, &samples, &mut stdout)
        .and_then(|_| stdout.flush())
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::BrokenPipe => Exit::BrokenPipe,
            _ => Exit::Failed(format!("writing to stdout: {e}")),
        })?;
    Ok(Exit::Ok)
}
