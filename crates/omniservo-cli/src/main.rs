//! `omniservo`: the command-line face of the method and its simulator.

mod args;
mod camera;
mod centre;
mod columns;
mod compare;
mod config;
mod error;
mod estimate;
#[cfg(feature = "ros2")]
mod keystore;
#[cfg(feature = "ros2")]
mod large_buffers;
mod output;
mod render;
mod repeat_out;
#[cfg(feature = "ros2")]
mod replay;
#[cfg(feature = "ros2")]
mod replay_node;
#[cfg(feature = "ros2")]
mod ros;
mod route;
mod shard;
mod simulate;
mod sweep;
mod sweep_repeat;
mod track;
mod triplet_csv;

use clap::Parser;
use error::CliError;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match args::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return report_clap(e),
    };
    // DDS's own log (RustDDS, DDS Security), silent unless RUST_LOG asks.
    #[cfg(feature = "ros2")]
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("off")).init();
    let result = match cli.command {
        args::Command::Simulate(a) => simulate::run(&a),
        args::Command::Report(a) => report(&a),
        args::Command::Estimate(a) => estimate::run(&a),
        args::Command::Sweep(a) => sweep::run_sweep(&a),
        args::Command::Compare(a) => compare::run(&a),
        args::Command::Render(a) => render::run(&a),
        args::Command::Track(a) => track::run(&a),
        args::Command::Camera(a) => camera::run(&a),
        args::Command::Centre(a) => centre::run(&a),
        args::Command::Teach(a) => route::teach(&a),
        args::Command::Repeat(a) => route::repeat(&a),
        args::Command::Route(a) => route::summary(&a),
        #[cfg(feature = "ros2")]
        args::Command::Ros(a) => ros::run_servo(&a),
        #[cfg(feature = "ros2")]
        args::Command::RosSim(a) => ros::run_sim(&a),
        #[cfg(feature = "ros2")]
        args::Command::Replay(a) => replay::run(&a),
        #[cfg(feature = "ros2")]
        args::Command::Keystore(a) => keystore::run(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// `omniservo report DIR`: a missing or foreign folder is bad input (exit 2).
fn report(a: &args::ReportArgs) -> Result<(), CliError> {
    use omniservo_report::html::{write_report, ReportError};
    match write_report(&a.dir) {
        Ok(path) => {
            crate::outln!("{}", path.display());
            Ok(())
        }
        Err(e @ (ReportError::Read { .. } | ReportError::BadSummary { .. })) => {
            Err(CliError::bad(e.to_string()))
        }
        Err(e) => Err(CliError::Failed(e.to_string())),
    }
}

/// Help and version go to stdout with 0; usage errors are one line on stderr with 2.
fn report_clap(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
        let _ = e.print();
        return ExitCode::SUCCESS;
    }
    if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
        let _ = e.print();
        return ExitCode::from(2);
    }
    let text = e.render().to_string();
    eprintln!("{}", one_line(&text));
    ExitCode::from(CliError::BAD_INPUT)
}

/// clap's error as one line: its `error:` line, and when that ends in a colon (a list
/// follows: "the following required arguments were not provided:"), the indented lines
/// after it.
fn one_line(text: &str) -> String {
    let mut lines = text.lines().skip_while(|l| !l.starts_with("error:"));
    let Some(first) = lines.next() else {
        return "error: invalid command line".into();
    };
    if !first.ends_with(':') {
        return first.to_string();
    }
    let items: Vec<&str> = lines
        .take_while(|l| l.starts_with(' '))
        .map(str::trim)
        .collect();
    format!("{first} {}", items.join(", "))
}
