//! What `simulate` writes: the text table, the JSON document, the CSV time series.

pub mod csv;
pub mod figures;
pub mod json;
pub mod table;

/// Writes a document and a newline to stdout. A reader that has gone away (`| head`) ends
/// the output quietly instead of panicking as `println!` does.
pub fn print_document(text: &str) -> Result<(), crate::error::CliError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{text}").and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(crate::error::CliError::io("cannot write to stdout", e))
        }
        _ => Ok(()),
    }
}

/// `println!` for the command's output: a reader that has gone away (`| head`) ends the
/// process quietly, as a Unix filter does, where `println!` would panic.
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::output::write_line(format_args!($($arg)*))
    };
}

pub fn write_line(args: std::fmt::Arguments<'_>) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|()| out.write_all(b"\n")) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: cannot write to stdout: {e}");
        std::process::exit(1);
    }
}
