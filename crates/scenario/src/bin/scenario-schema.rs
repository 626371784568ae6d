//! scenario-schema [-o PATH]
//!
//! Print the JSON Schema of the scenario file, generated from the scenario types: pretty JSON
//! with a trailing newline, to standard output or to PATH. `docs/scenario.schema.json` is its
//! output; regenerate it with `cargo run -p scenario --bin scenario-schema -- -o docs/scenario.schema.json`.

use clap::Parser;
use std::path::PathBuf;
use std::process::ExitCode;

/// Print the JSON Schema of the scenario file.
#[derive(Parser)]
#[command(version, long_about = None)]
struct Args {
    /// Write the schema to this file instead of standard output.
    #[arg(short = 'o', long = "output")]
    output: Option<PathBuf>,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let text = serde_json::to_string_pretty(&scenario::json_schema()).expect("a JSON value always serialises") + "\n";
    match &args.output {
        None => print!("{text}"),
        Some(path) => {
            if let Err(e) = std::fs::write(path, text) {
                eprintln!("scenario-schema: cannot write {}: {e}", path.display());
                return ExitCode::FAILURE;
            }
        }
    }
    ExitCode::SUCCESS
}
